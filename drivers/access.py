"""Users, passwords and access control of the robot's router (``regrasp sim --secure``).

The router authenticates every client by user name and password (zenoh ``transport/auth/usrpwd``,
a ``user:password`` dictionary file) and filters what each user may do with the rules of
``config/zenoh/access_control.json5`` (default deny):

- ``driver``, ``executive``: everything under ``rbt/<robot>/``;
- ``monitor``: subscribe to, query and watch liveliness on ``state/``, ``bt/`` and ``alive/`` only.

Nothing here holds a password of its own: :func:`generate_credentials` writes fresh random ones
(``secrets``) when the stand-in starts; a lab passes its own dictionary instead. Clients read
their password from a one-line file (:func:`read_password_file`).
"""

from __future__ import annotations

import os
import secrets
from dataclasses import dataclass, field
from pathlib import Path

from drivers.errors import ZenohConfigError

USERS = ("driver", "executive", "monitor")
ACCESS_CONTROL_JSON5 = Path(__file__).resolve().parents[1] / "config" / "zenoh" / "access_control.json5"
ROBOT_PLACEHOLDER = "{robot}"


class CredentialsError(ZenohConfigError):
    """A credentials dictionary or password file is missing or malformed (bad input, exit 2)."""


@dataclass(frozen=True)
class Credentials:
    """A zenoh user and its password (the password never shows in ``repr``)."""

    user: str
    password: str = field(repr=False)

    def __post_init__(self) -> None:
        _check_user(self.user, "user")
        _check_password(self.password, f"password of {self.user!r}")


def _check_user(user: str, what: str) -> None:
    if user not in USERS:
        raise CredentialsError(f"{what} {user!r} is not a regrasp user; valid users: {', '.join(USERS)}")


def _check_password(password: str, what: str) -> None:
    if not password or any(c.isspace() for c in password):
        raise CredentialsError(f"{what} is empty or contains whitespace")


def _read_text(path: Path, what: str) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError as e:
        raise CredentialsError(f"{what} {path} does not exist") from e
    except (OSError, UnicodeDecodeError) as e:
        raise CredentialsError(f"cannot read {what} {path}: {e}") from e


def read_password_file(path: str | Path) -> str:
    """The password in ``path``: one line (a trailing newline is allowed), no whitespace inside."""
    text = _read_text(Path(path), "password file")
    lines = text.splitlines()
    if len(lines) != 1:
        raise CredentialsError(f"password file {path} must hold exactly one line, it has {len(lines)}")
    _check_password(lines[0], f"the password in {path}")
    return lines[0]


def credentials_from_files(user: str | None, password_file: str | None) -> Credentials | None:
    """``--user U --password-file F`` of a command as Credentials; None when both are absent."""
    if user is None and password_file is None:
        return None
    if user is None or password_file is None:
        raise CredentialsError("--user and --password-file go together")
    _check_user(user, "--user")
    return Credentials(user, read_password_file(password_file))


def load_dictionary(path: str | Path) -> dict[str, str]:
    """user -> password of a zenoh ``user:password`` dictionary file (blank lines and ``#`` comments skipped)."""
    out: dict[str, str] = {}
    for n, raw in enumerate(_read_text(Path(path), "credentials file").splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        user, sep, password = line.partition(":")
        if not sep:
            raise CredentialsError(f"{path}:{n}: expected user:password")
        _check_user(user, f"{path}:{n}: user")
        _check_password(password, f"{path}:{n}: password of {user!r}")
        if user in out:
            raise CredentialsError(f"{path}:{n}: user {user!r} appears twice")
        out[user] = password
    if not out:
        raise CredentialsError(f"credentials file {path} names no user; valid users: {', '.join(USERS)}")
    return out


def _write_private(path: Path, text: str) -> None:
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(text)


def generate_credentials(folder: str | Path) -> Path:
    """Fresh random passwords for every user in a new ``folder``; returns the dictionary's path.

    Writes ``folder/credentials`` (the router's ``user:password`` dictionary) and
    ``folder/<user>.password`` (what ``--password-file`` reads), all readable by the owner only.
    """
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=False, mode=0o700)
    except OSError as e:
        raise CredentialsError(f"cannot create credentials folder {folder}: {e}") from e
    passwords = {user: secrets.token_urlsafe(24) for user in USERS}
    _write_private(folder / "credentials", "".join(f"{u}:{p}\n" for u, p in passwords.items()))
    for user, password in passwords.items():
        _write_private(folder / f"{user}.password", password + "\n")
    return folder / "credentials"


def access_control_json5(robot: str, path: Path | None = None) -> str:
    """The access-control json5 of ``path`` (default ``config/zenoh/access_control.json5``) for ``robot``."""
    if not robot or any(c in robot for c in "/*$?#@"):
        raise ZenohConfigError(f"robot name {robot!r} must be a non-empty key chunk without / * $ ? # @")
    path = path or ACCESS_CONTROL_JSON5
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise ZenohConfigError(f"cannot read access control config {path}: {e}") from e
    if ROBOT_PLACEHOLDER not in text:
        raise ZenohConfigError(f"access control config {path} has no {ROBOT_PLACEHOLDER} in its key expressions")
    return text.replace(ROBOT_PLACEHOLDER, robot)
