"""CTest: the quick-start run that could only skip (port 8080 taken, PyPI
unreachable, a tool missing) exits 77, so CTest shows "Not Run" with the
reason instead of a silent pass."""

from __future__ import annotations

import os

_counts = {"skipped": 0, "failed": 0}


def pytest_runtest_logreport(report):
    if report.skipped:
        _counts["skipped"] += 1
    elif report.failed:
        _counts["failed"] += 1


def pytest_sessionfinish(session, exitstatus):
    code = os.environ.get("PHOTONMAP_SKIP_RC")
    if code and exitstatus == 0 and _counts["skipped"] and not _counts["failed"]:
        session.exitstatus = int(code)
