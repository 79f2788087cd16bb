"""Deprecated alias of `evorobo.studies.report_site` (renamed for what it holds: the report with
the studies' pages). Use `evorobo.build_report`; this alias goes in a later release."""

import warnings

from evorobo.studies.report_site import build_report  # noqa: F401

warnings.warn("evorobo.studies.pages is deprecated: use evorobo.build_report "
              "(evorobo.studies.report_site)", DeprecationWarning, stacklevel=2)
