"""Readings of the seed's rows (`rig.seed`) against the systems they assume."""

import numpy as np
import pytest

from rig import seed


@pytest.mark.parametrize("mass_ratio", [1.0, 0.76])
def test_the_one_hub_mode_reading_recovers_a_hub_on_two_tires(mass_ratio):
    """Each tire alone shakes a mass ``mass_ratio`` times the car's hub mass; in the car the
    tire and a suspension spring hold the hub. Given one tire's car and both tires alone, the
    reading puts the other tire's car where its closed form is."""
    hub_kg, suspension_n_per_m = 0.85, 25e3
    tires_n_per_m = {"stock": 75e3, "soft": 53e3}

    def hz(k, mass):
        return np.sqrt(k / mass) / (2 * np.pi)

    alone = {t: hz(k, mass_ratio * hub_kg) for t, k in tires_n_per_m.items()}
    car = {t: hz(k + suspension_n_per_m, hub_kg) for t, k in tires_n_per_m.items()}
    got = seed.car_top_if_suspension_adds_alike_hz(
        alone["stock"], alone["soft"], car["soft"], mass_ratio
    )
    assert got == pytest.approx(car["stock"], rel=1e-12)


def test_the_seeds_soft_car_puts_the_stock_wire_car_above_the_stinger_cars_top():
    """On the reading, the seed's soft-tire car (above its tire alone) puts the stock wire car
    above the soft car's top for any tire-alone mass, highest at equal masses: above the stock
    tire alone, where the stinger car tops below it (the conflict the tire-known report shows);
    a mass ratio outside (0, 1] is refused."""
    soft_car = seed.SOFT_CAR["peaks_measured_hz"][-1]
    stock, soft = seed.TIRE_ALONE_HZ["stock"], seed.TIRE_ALONE_HZ["soft"]
    tops = [
        seed.car_top_if_suspension_adds_alike_hz(stock, soft, soft_car, r) for r in (0.01, 0.5, 1.0)
    ]
    assert (
        soft_car < tops[0] < tops[1] < tops[2] == pytest.approx(seed.STOCK_WIRE_CAR_TOP_IMPLIED_HZ)
    )
    assert seed.STOCK_WIRE_CAR_TOP_IMPLIED_HZ > stock > seed.DOMINANT_PEAK_HZ
    for bad in (0.0, 1.5):
        with pytest.raises(ValueError, match="mass_ratio"):
            seed.car_top_if_suspension_adds_alike_hz(stock, soft, soft_car, bad)
