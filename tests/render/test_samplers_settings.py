"""make_sampler: 0.8 defaults, lowdiscrepancy's power-of-two rounding, deprecated
xsamples/ysamples, metropolis/erpt falling back to random, unknown pixel samplers."""

import numpy as np
import pytest

from luxwarp.lxs.errors import Diagnostics, FileLoc
from luxwarp.lxs.params import Param, ParamSet
from luxwarp.render.samplers import make_sampler
from luxwarp.scene.description import Entity


def sampler(type_, **params):
    ps = ParamSet()
    for name, value in params.items():
        if isinstance(value, str):
            ps.add(Param("string", name, [value], FileLoc("t")))
        else:
            ps.add(Param("integer", name, np.array([value], float), FileLoc("t")))
    return Entity("sampler", type_, ps, FileLoc("t"))


def test_defaults():
    s = make_sampler(None)
    assert (s.type, s.pixelsamples, s.pixelsampler) == ("random", 4, "vegas")
    s = make_sampler(sampler("lowdiscrepancy"))
    assert (s.type, s.pixelsamples, s.pixelsampler, s.log2_pixelsamples) == ("lowdiscrepancy", 4, "vegas", 2)


@pytest.mark.parametrize("given,used", [(1, 1), (5, 8), (16, 16), (17, 32)])
def test_lowdiscrepancy_rounds_up_to_a_power_of_two(given, used):
    diag = Diagnostics()
    s = make_sampler(sampler("lowdiscrepancy", pixelsamples=given, pixelsampler="hilbert"), diag)
    assert s.pixelsamples == used and s.pixelsampler == "hilbert"
    assert (len(diag.warnings) == 1) == (given != used)
    p = s.device_params()
    assert (p.type, p.pixelsamples, 1 << p.log2_pixelsamples) == (1, used, used)


def test_random_keeps_any_count_and_reads_deprecated_xy_samples():
    assert make_sampler(sampler("random", pixelsamples=5)).pixelsamples == 5
    diag = Diagnostics()
    assert make_sampler(sampler("random", xsamples=3), diag).pixelsamples == 6  # ysamples defaults to 2
    assert any("deprecated" in w.message for w in diag.warnings)
    diag = Diagnostics()
    assert make_sampler(sampler("random", pixelsamples=0), diag).pixelsamples == 1 and diag.warnings


@pytest.mark.parametrize("name", ["metropolis", "erpt"])
def test_mlt_samplers_fall_back_to_random(name):
    diag = Diagnostics()
    s = make_sampler(sampler(name, pixelsamples=64), diag, seed=9)
    assert (s.type, s.requested, s.seed) == ("random", name, 9)
    assert any(name in w.message and "random" in w.message for w in diag.warnings)
    assert s.device_params().type == 0


def test_pixelsampler_names():
    diag = Diagnostics()
    assert make_sampler(sampler("random", pixelsampler="spiral"), diag).pixelsampler == "linear"
    assert any("spiral" in w.message for w in diag.warnings)
    s = make_sampler(sampler("random", pixelsampler="random"))
    np.testing.assert_array_equal(s.pixel_order((0, 5, 0, 3)), np.arange(15))  # 0.8: "random" is linear


def test_loaded_pixelsampler_choice_is_warned_about_once():
    # the registry already says "spiral" is not a pixel sampler; make_sampler must not repeat it
    from luxwarp.scene.loader import load_string

    diag = Diagnostics()
    desc = load_string('Sampler "random" "string pixelsampler" ["spiral"]\nWorldBegin\nWorldEnd\n',
                       diagnostics=diag)
    assert make_sampler(desc.sampler, diag).pixelsampler == "linear"
    assert sum("spiral" in w.message for w in diag.warnings) == 1, [str(w) for w in diag.warnings]
