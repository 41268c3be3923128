"""The error hierarchy: user mistakes are distinct from failures of the tool itself.

A :class:`UserError` carries a message that names the file, field, value and the allowed
range; the CLI prints it without a traceback and exits with 2, the MCP server turns it into an
``isError`` result. Anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = [
    "PhysLayerError",
    "UserError",
    "InputFileError",
    "Problem",
    "InvalidPlan",
    "PhysicsCheckFailed",
]


class PhysLayerError(Exception):
    """Base of every error the tool raises on purpose."""

    exit_code = 1


class UserError(PhysLayerError):
    """Bad input: the message says what, which value and what is allowed."""

    exit_code = 2


class InputFileError(UserError):
    """A file the user named is missing, unreadable or of the wrong kind."""

    def __init__(self, path: Any, problem: str):
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}")


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a document: where, what was there, what is allowed."""

    loc: str  # JSON pointer, e.g. /objects/0/mass_kg
    message: str
    value: Any = None
    allowed: str | None = None
    source: str = "schema"  # schema | model | semantic

    def to_dict(self) -> dict[str, Any]:
        d = {"loc": self.loc or "/", "msg": self.message}
        if self.value is not None:
            d["observed"] = self.value
        if self.allowed:
            d["allowed"] = self.allowed
        return d

    def __str__(self) -> str:
        s = f"{self.loc or '/'}: {self.message}"
        if self.value is not None:
            s += f" (got {self.value!r})"
        if self.allowed:
            s += f"; allowed: {self.allowed}"
        return s


class InvalidPlan(UserError):
    """A plan failed validation; ``problems`` lists every issue found."""

    def __init__(self, problems: list[Problem], source: str = "plan"):
        self.problems = list(problems)
        lines: list[str] = []
        for i, p in enumerate(self.problems):
            line = f"  {str(p)[:400]}"
            if sum(map(len, lines)) + len(line) > 1700:  # bounded: a person and a model both read it
                lines.append(f"  ... and {len(self.problems) - i} more")
                break
            lines.append(line)
        super().__init__(f"{source}: {len(self.problems)} problem(s)\n" + "\n".join(lines))


class PhysicsCheckFailed(PhysLayerError):
    """Physics checks still fail after the retries (CLI exit code 3)."""

    exit_code = 3

    def __init__(self, message: str, report: Any = None):
        self.report = report
        super().__init__(message)
