"""Shared test configuration: a non-interactive plotting backend for tests that draw."""

import matplotlib

matplotlib.use("Agg")
