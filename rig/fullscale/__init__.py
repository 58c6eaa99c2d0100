"""The seed's full-scale systems: the rigid-ring tire quarter car of §5.2 (`rigid_ring`, tested in
the time domain by `time_test`) and the CenTiRe quarter-car rig of §4.1 (`centire`)."""
