"""Argument types and checks shared by the subcommands' parsers."""

import argparse
import math
import os

from launcher import constants
from launcher.common import UsageError


def positive_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value) or value <= 0.0:
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return text.strip()  # validated, but handed to the binary exactly as written


def key_value(text):
    key, sep, _ = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    return text


def domain_id(text):
    try:
        value = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    try:
        top = constants.max_domain_id()
    except UsageError as e:  # a broken fleet_constants.json, reported as this option's error
        raise argparse.ArgumentTypeError(str(e)) from None
    if not 0 <= value <= top:
        raise argparse.ArgumentTypeError(f"must be in [0, {top}], got {text!r}")
    return value


def existing_file(path):
    if not os.path.exists(path):
        raise UsageError(f"scenario file {path} not found")
    if not os.path.isfile(path):
        raise UsageError(f"scenario {path} is not a regular file")
    if not os.access(path, os.R_OK):
        raise UsageError(f"scenario file {path} is not readable")


def make_out_dir(path):
    if os.path.exists(path) and not os.path.isdir(path):
        raise UsageError(f"--out {path} exists and is not a directory")
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as e:
        raise UsageError(f"cannot create --out directory {path}: {e.strerror}") from None
