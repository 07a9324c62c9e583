"""Fixtures shared by the tests."""

import matplotlib
import pytest

from support import compile_ramp_p5, find_compiler, find_listing

matplotlib.use("Agg")   # plots in tests never need a screen


@pytest.fixture(autouse=True)
def _close_figures():
    # Figures a test draws are closed after it, so that they do not pile up
    # (pyplot keeps every figure until closed).
    yield
    import matplotlib.pyplot as plt
    plt.close("all")


@pytest.fixture(scope="session")
def c_ramp_p5(tmp_path_factory):
    """Factory: rate -> runner of the compiled C listing (skips without it)."""
    if find_listing() is None:
        pytest.skip("RAMP_BIAS.c not found (set RAMPSYS_RAMP_BIAS_C to the "
                    "listing's path); the bit-exact check against the live C "
                    "is skipped, the stored C reference still runs")
    if find_compiler() is None:
        pytest.skip("no C compiler (cc, gcc or clang) on PATH; the bit-exact "
                    "check against the live C is skipped")
    built = {}

    def factory(rate):
        if rate not in built:
            built[rate] = compile_ramp_p5(
                rate, tmp_path_factory.mktemp(f"c{rate}"))
        return built[rate]

    return factory

