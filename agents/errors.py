"""The one exception the CLI turns into a one-line message (exit code 2, no traceback)."""

from __future__ import annotations

__all__ = ["UsageError"]


class UsageError(Exception):
    """A mistake the user can fix (bad path, unknown agent, mismatched model); says how."""
