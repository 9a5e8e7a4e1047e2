"""The weave settings tried for ``paper-scan`` (results/tuning/README.md): plug-in factories.

Run with ``PYTHONPATH=results/tuning python -m harness.evaluate --controller exp:s20 ...``; the module
name ``exp`` is part of the controller column of the committed rows.
"""

from avoidance.paper import PaperConfig, PaperController


def scan5():
    return PaperController(PaperConfig(scan_amplitude_deg=5.0))


def scan10():
    return PaperController(PaperConfig(scan_amplitude_deg=10.0))


def s10p4():
    return PaperController(PaperConfig(scan_amplitude_deg=10.0, scan_period_s=4.0))


def s10p8():
    return PaperController(PaperConfig(scan_amplitude_deg=10.0, scan_period_s=8.0))


def s15():
    return PaperController(PaperConfig(scan_amplitude_deg=15.0))


def s20():  # the setting `paper-scan` took (scanning_paper_controller)
    return PaperController(PaperConfig(scan_amplitude_deg=20.0))
