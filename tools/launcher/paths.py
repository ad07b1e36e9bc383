"""Where the launcher finds things: the binaries ($FLOTILLA_BIN_DIR, else <repo>/build/bin) and
the Python helpers it loads by path (plots, timing report, campaigns, network namespaces)."""

import importlib.util
import os
import sys

from launcher.common import UsageError

TOOLS_DIR = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
REPO_ROOT = os.path.dirname(TOOLS_DIR)
FLOTILLA_SCRIPT = os.path.join(TOOLS_DIR, "flotilla")  # `faults` runs each case through it
BUILD_HINT = "cmake -S . -B build && cmake --build build -j2"

PLOT_SCRIPT = os.path.join(TOOLS_DIR, "plots", "plot_run.py")
TIMING_MODULE = os.path.join(TOOLS_DIR, "timing", "timing_report.py")
TIMING_PLOT_SCRIPT = os.path.join(TOOLS_DIR, "plots", "plot_timing.py")
CAMPAIGN_MODULE = os.path.join(TOOLS_DIR, "faults", "campaign.py")
CAMPAIGN_PLOT_SCRIPT = os.path.join(TOOLS_DIR, "plots", "plot_campaign.py")
ENVELOPE_PLOT_SCRIPT = os.path.join(TOOLS_DIR, "plots", "plot_envelope.py")
NETNS_MODULE = os.path.join(TOOLS_DIR, "netns", "namespaces.py")

REPRODUCE_BINARY = "flotilla-reproduce"
SCENARIO_INFO_BINARY = "flotilla-scenario-info"
PLANT_BINARY = "flotilla-plant"
VESSEL_BINARY = "flotilla-vessel"
GATEWAY_BINARY = "flotilla-gateway"
PINGPONG_BINARY = "flotilla-dds-pingpong"


def bin_dir():
    env = os.environ.get("FLOTILLA_BIN_DIR")
    return env if env else os.path.join(REPO_ROOT, "build", "bin")


def find_binary(name):
    path = os.path.join(bin_dir(), name)
    if not os.path.isfile(path):
        raise UsageError(f"{path} not found; build first: {BUILD_HINT}")
    if not os.access(path, os.X_OK):
        raise UsageError(f"{path} is not executable; build first: {BUILD_HINT}")
    return path


def load_module(name, path):
    """The module at path, loaded once (so that its classes, exceptions too, are one and the same)."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def load_plotter():
    return load_module("flotilla_plot_run", PLOT_SCRIPT)
