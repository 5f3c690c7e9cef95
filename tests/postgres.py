"""A real PostgreSQL for the tests: Debian's `postgresql`, a cluster made by `initdb` in
a temporary folder, served by `pg_ctl` on a free loopback port and its own socket
folder, stopped by its pid. PostgreSQL refuses to run as root, so under root the
cluster belongs to the `postgres` account the package creates."""

from __future__ import annotations

import os
import pwd
import shutil
import signal
import subprocess
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from server.local_site import free_port
from server.records.postgres_binaries import postgres_binary

SERVER_ACCOUNT = "postgres"


def available() -> bool:
    return all(postgres_binary(name) for name in ("initdb", "pg_ctl")) and (os.geteuid() != 0 or _account())


def _account() -> pwd.struct_passwd | None:
    try:
        return pwd.getpwnam(SERVER_ACCOUNT)
    except KeyError:
        return None


def _run(command: list[str], account: pwd.struct_passwd | None) -> None:
    if account:  # root: as the postgres account, with no way back
        command = ["setpriv", f"--reuid={account.pw_uid}", f"--regid={account.pw_gid}", "--init-groups", *command]
    subprocess.run(command, check=True, capture_output=True, text=True)


@contextmanager
def running_postgres() -> Iterator[str]:
    """Yields a SQLAlchemy URL of a new, empty PostgreSQL database."""
    account = _account() if os.geteuid() == 0 else None
    folder = Path(tempfile.mkdtemp(prefix="realismo-postgres-"))
    if account:
        os.chown(folder, account.pw_uid, account.pw_gid)
    data, port = folder / "data", free_port()
    _run([postgres_binary("initdb"), "-D", str(data), "-A", "trust", "-U", "realismo", "--no-sync", "-E", "UTF8"],
         account)
    _run([postgres_binary("pg_ctl"), "-D", str(data), "-w", "-l", str(folder / "server.log"), "-o",
          f"-p {port} -k {folder} -c listen_addresses=127.0.0.1 -c fsync=off", "start"], account)
    pid = int((data / "postmaster.pid").read_text().split()[0])
    try:
        yield f"postgresql+psycopg://realismo@127.0.0.1:{port}/postgres"
    finally:
        try:  # waits until the postmaster has gone
            _run([postgres_binary("pg_ctl"), "-D", str(data), "-w", "-m", "immediate", "stop"], account)
        except subprocess.CalledProcessError:
            os.kill(pid, signal.SIGKILL)  # by its pid, whatever pg_ctl thinks
        shutil.rmtree(folder, ignore_errors=True)
