"""The FRF container: validation, selection and quantity conversion."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fbs
from fbs import FRF, FrequencyAxisError


def make(n_freq=4, outs=("a:z", "b:z"), ins=("a:z",), f0=1.0):
    f = f0 + np.arange(n_freq, dtype=float)
    H = (
        np.arange(n_freq * len(outs) * len(ins), dtype=float).reshape(n_freq, len(outs), len(ins))
        + 1j
    )
    return FRF(f, H, outs, ins)


def test_valid_frf_is_read_only_and_selects_by_label():
    frf = make(outs=("a:z", "b:z", "c:z"), ins=("a:z", "c:z"))
    assert frf.H.flags.writeable is False
    sub = frf.select(["c:z", "a:z"], ["c:z"])
    assert sub.outputs == ("c:z", "a:z") and sub.inputs == ("c:z",)
    np.testing.assert_array_equal(sub.H[:, 0, 0], frf.H[:, 2, 1])
    np.testing.assert_array_equal(sub.H[:, 1, 0], frf.H[:, 0, 1])
    np.testing.assert_array_equal(frf.response("b:z", "c:z"), frf.H[:, 1, 1])


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        (
            dict(H=np.ones((4, 2))),
            fbs.ShapeError,
            "H must have shape (n_freq, n_out, n_in) = (4, 2, 1); got (4, 2)",
        ),
        (
            dict(frequency_hz=[1.0, 2.0, 2.0, 3.0]),
            fbs.FrequencyAxisError,
            "frequency_hz must be strictly increasing; line 2 (2.0 Hz) follows 2.0 Hz",
        ),
        (
            dict(frequency_hz=[1.0, 2.0, np.nan, 3.0]),
            fbs.NonFiniteError,
            "frequency_hz holds nan at line 2",
        ),
        (
            dict(frequency_hz=[-1.0, 2.0, 3.0, 4.0]),
            fbs.FrequencyAxisError,
            "frequency_hz must be non-negative; line 0 is -1.0 Hz",
        ),
        (dict(outputs=("a:z", "a:z")), fbs.LabelError, "outputs has duplicate label 'a:z'"),
        (
            dict(inputs="a:z"),
            fbs.LabelError,
            "inputs must be a sequence of labels, got the string 'a:z'",
        ),
        (
            dict(quantity="compliance"),
            fbs.QuantityError,
            "quantity must be one of 'receptance', 'mobility', 'accelerance'; got 'compliance'",
        ),
    ],
)
def test_invalid_construction_names_argument_and_value(kwargs, error, message):
    args = dict(
        frequency_hz=[1.0, 2.0, 3.0, 4.0],
        H=np.ones((4, 2, 1)),
        outputs=("a:z", "b:z"),
        inputs=("a:z",),
    )
    args.update(kwargs)
    with pytest.raises(error) as info:
        FRF(**args)
    assert str(info.value) == message
    assert isinstance(info.value, ValueError)


def test_non_finite_H_is_located():
    H = np.ones((4, 2, 1), dtype=complex)
    H[3, 1, 0] = np.inf
    with pytest.raises(fbs.NonFiniteError) as info:
        FRF([1.0, 2.0, 3.0, 4.0], H, ("a:z", "b:z"), ("a:z",))
    assert (
        str(info.value)
        == "H has 1 non-finite values; first at line 3 (4.0 Hz), output 'b:z', input 'a:z'"
    )


def test_unknown_label_lists_the_valid_ones():
    with pytest.raises(fbs.LabelError) as info:
        make().select(["x:z"], None)
    assert (
        str(info.value)
        == "outputs label 'x:z' is not an output of this FRF (outputs: 'a:z', 'b:z')"
    )


def test_conversion_factors_follow_e_plus_j_omega_t():
    frf = make()
    w = 2 * np.pi * frf.frequency_hz
    np.testing.assert_allclose(frf.to("mobility").H, frf.H * (1j * w)[:, None, None])
    np.testing.assert_allclose(frf.to("accelerance").H, -frf.H * (w**2)[:, None, None])
    assert frf.to("receptance") is frf


def test_conversion_refuses_division_at_zero_hz():
    frf = make(f0=0.0).replace(quantity="accelerance")
    with pytest.raises(fbs.FrequencyAxisError) as info:
        frf.to("receptance")
    assert (
        str(info.value)
        == "cannot convert accelerance to receptance at 0 Hz (line 0): it divides by j*omega"
    )


def test_axis_and_quantity_mismatch_messages():
    a, b = make(), make(n_freq=5)
    with pytest.raises(fbs.FrequencyAxisError) as info:
        a.check_compatible(b, ("assembled", "residual"))
    assert str(info.value) == "frequency axes differ: assembled has 4 lines, residual 5"
    c = make(f0=1.5)
    with pytest.raises(fbs.FrequencyAxisError) as info:
        a.check_compatible(c, ("assembled", "residual"))
    assert str(info.value) == (
        "frequency axes differ: assembled and residual have 4 lines but differ at line 0 (1.0 Hz vs 1.5 Hz)"
    )
    with pytest.raises(fbs.QuantityError) as info:
        a.check_compatible(a.to("mobility"), ("assembled", "residual"))
    assert str(info.value) == "quantity differs: assembled is 'receptance', residual is 'mobility'"


quantities = st.sampled_from(fbs.QUANTITIES)


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 30),
    st.integers(1, 4),
    st.integers(1, 4),
    quantities,
    quantities,
    st.integers(0, 2**31 - 1),
)
def test_quantity_round_trip_is_exact_to_round_off(n_freq, n_out, n_in, q1, q2, seed):
    rng = np.random.default_rng(seed)
    f = np.cumsum(rng.uniform(0.1, 5.0, n_freq))
    H = rng.standard_normal((n_freq, n_out, n_in)) + 1j * rng.standard_normal((n_freq, n_out, n_in))
    frf = FRF(f, H, [f"o{i}" for i in range(n_out)], [f"i{j}" for j in range(n_in)], q1)
    back = frf.to(q2).to(q1)
    np.testing.assert_allclose(back.H, frf.H, rtol=1e-12, atol=0)
    assert back.quantity == q1


def test_a_band_keeps_its_lines_and_an_empty_band_is_refused():
    f = np.arange(1.0, 11.0)
    frf = FRF(f, (f + 1j * f)[:, None, None] * np.ones((1, 2, 1)), ["a", "b"], ["a"], "mobility")
    part = frf.band(3.0, 5.5)
    np.testing.assert_array_equal(part.frequency_hz, [3.0, 4.0, 5.0])
    np.testing.assert_array_equal(part.H, frf.H[2:5])
    assert (part.outputs, part.inputs, part.quantity) == (frf.outputs, frf.inputs, "mobility")
    with pytest.raises(FrequencyAxisError, match="no line in 10.5-12 Hz: .* span 1-10 Hz"):
        frf.band(10.5, 12.0)
    with pytest.raises(FrequencyAxisError, match="finite f_min <= f_max"):
        frf.band(5.0, 3.0)


def test_interpolation_is_exact_on_lines_and_linear_between_and_refuses_extrapolation():
    """A response linear in frequency is interpolated exactly anywhere; on its own lines any
    response is returned as it is."""
    f = np.linspace(2.0, 20.0, 10)
    linear = FRF(f, ((3 - 2j) * f + 1j)[:, None, None], ["x"], ["x"])
    g = np.array([2.0, 2.5, 7.3, 19.99, 20.0])
    np.testing.assert_allclose(
        linear.interpolated(g).response("x", "x"), (3 - 2j) * g + 1j, rtol=1e-14
    )
    rng = np.random.default_rng(0)
    rough = FRF(f, rng.standard_normal((10, 2, 2)) + 1j, ["x", "y"], ["x", "y"], "accelerance")
    same = rough.interpolated(f)
    np.testing.assert_array_equal(same.H, rough.H)
    assert same.quantity == "accelerance"
    with pytest.raises(FrequencyAxisError, match="cannot interpolate at 21 Hz: .* 2-20 Hz"):
        rough.interpolated([5.0, 21.0])
