"""Ray's token authentication, as pbtrack meets it (Ray 2.61 and newer turn it on for every
cluster by default).

- A running cluster (``--address``): the driver finds its token where Ray looks, in this
  order: ``RAY_AUTH_TOKEN``, the file ``RAY_AUTH_TOKEN_PATH`` names, ``~/.ray/auth_token``.
  :func:`check_token` says in one line what is missing before Ray is asked; a token that the
  cluster refuses is said in one line by :func:`refused`.
- A local Ray of pbtrack's own: a token made for this process and handed to it in the
  environment, so that nothing is written into the user's home (a bare ``ray.init()`` would
  write ``~/.ray/auth_token``), and its servers listen on the loopback interface only.
"""

from __future__ import annotations

import contextlib
import functools
import os
import secrets
import sys
from collections.abc import Iterator
from pathlib import Path

from pbtrack.errors import ScenarioError

TOKEN = "RAY_AUTH_TOKEN"
TOKEN_PATH = "RAY_AUTH_TOKEN_PATH"
MODE = "RAY_AUTH_MODE"
LOOPBACK_ONLY = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"
"""Ray's switch (read when ``ray`` is imported) that, at 0, keeps a node on 127.0.0.1 (its
name is Ray's: it is also what keeps Ray on loopback on Windows and macOS)."""
FIX = (
    "copy the output of `ray get-auth-token` on the head node into ~/.ray/auth_token, "
    f"or into a file that {TOKEN_PATH} names (a cluster started with {MODE}=disabled: set "
    f"{MODE}=disabled here too)"
)


def default_token_path() -> Path:
    return Path.home() / ".ray" / "auth_token"


def token_source() -> str | None:
    """Where Ray will read this driver's token from, or None when there is none. A
    ``RAY_AUTH_TOKEN_PATH`` that names no readable, non-empty file is refused here: Ray
    would abort the whole process on it."""
    if os.environ.get(TOKEN, "").strip():
        return TOKEN
    named = os.environ.get(TOKEN_PATH)
    if named:
        try:
            if Path(named).read_text().strip():
                return named
            problem = "is empty"
        except OSError as exc:
            problem = f"cannot be read ({exc.strerror or exc})"
        raise ScenarioError("--address", None, f"{TOKEN_PATH}={named} {problem}; {FIX}")
    path = default_token_path()
    with contextlib.suppress(OSError):
        if path.read_text().strip():
            return str(path)
    return None


def token_required() -> bool:
    """Whether this Ray client authenticates with a token (its ``RAY_AUTH_MODE``)."""
    try:
        from ray._raylet import AuthenticationMode, get_authentication_mode
    except ImportError:  # a Ray from before token authentication
        return False
    return bool(get_authentication_mode() == AuthenticationMode.TOKEN)


def check_token(address: str) -> str | None:
    """Before joining the cluster at ``address``: one line naming the fix when a token is
    needed and none is found. Returns where the token comes from (None: none needed)."""
    if not token_required():
        return None
    source = token_source()
    if source is None:
        raise ScenarioError(
            "--address",
            None,
            f"the Ray cluster at {address} needs an authentication token and this machine "
            f"has none; {FIX}",
        )
    return source


def refused(address: str, source: str | None) -> ScenarioError:
    """The one line for a cluster that refused this driver's token."""
    where = f" (read from {source})" if source else ""
    problem = f"the Ray cluster at {address} refused this machine's token{where}; {FIX}"
    return ScenarioError("--address", None, problem)


@functools.cache
def _process_token() -> str:
    """One token for every local Ray of this process (Ray's client keeps the first it reads)."""
    return secrets.token_hex(32)


@contextlib.contextmanager
def local_ray_environment() -> Iterator[None]:
    """The environment for a local Ray of pbtrack's own, put back afterwards: a token of
    this process's (unless the user set one) and, when Ray is not imported yet, loopback only."""
    saved = {name: os.environ.get(name) for name in (TOKEN, LOOPBACK_ONLY)}
    if not os.environ.get(TOKEN) and not os.environ.get(TOKEN_PATH):
        os.environ[TOKEN] = _process_token()
    if "ray" not in sys.modules:
        os.environ.setdefault(LOOPBACK_ONLY, "0")
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value
