"""One error hierarchy for the whole tool, each class carrying its documented exit code.

Exit codes: 0 ok, 1 internal error, 2 usage, 3 bad config or cell, 4 bad or mismatched
artefact, 5 infeasible task. A user error is raised as one of these with a one-line message
that names the file, the field or the task point, and the fix; the CLI prints it without a
traceback.
"""

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_USAGE = 2
EXIT_CONFIG = 3
EXIT_ARTEFACT = 4
EXIT_INFEASIBLE = 5


class FpcellError(Exception):
    """Root of every error the tool reports to a user."""

    exit_code = EXIT_INTERNAL


class UsageError(FpcellError):
    """Wrong command-line use (missing file, bad option value)."""

    exit_code = EXIT_USAGE


class ConfigError(FpcellError):
    """A config or cell file is missing, malformed or inconsistent."""

    exit_code = EXIT_CONFIG


class ArtefactError(FpcellError):
    """An artefact file is of another kind, a newer major version, truncated or corrupt."""

    exit_code = EXIT_ARTEFACT


class InfeasibleError(FpcellError):
    """The task cannot be done in this cell (the message says which points and why)."""

    exit_code = EXIT_INFEASIBLE
