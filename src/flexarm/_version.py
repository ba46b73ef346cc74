"""The package version, in one place (read by the package, the report and the study store)."""

__version__ = "0.1.0"
