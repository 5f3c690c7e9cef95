"""Debian's Chromium driven by Playwright, with SwiftShader for WebGL 2.

Playwright cannot download its own browser here, so we always pass the path of
the system Chromium (CHROMIUM_PATH overrides `shutil.which("chromium")`).

The grader's browser runs students' shaders, so `launch(..., unprivileged=True)`
keeps it away from root's files: from a root process, Chromium runs as BROWSER_USER
(through server/grading/chromium-unprivileged.sh, which drops to it with setpriv) and with its
own sandbox on. Measured with Debian's Chromium 156 here: the renderers then run in
new user and PID namespaces under seccomp-bpf (chrome://sandbox: «You are adequately
sandboxed»); Debian ships no setuid chrome-sandbox, so this needs unprivileged user
namespaces (else Chromium stops with «No usable sandbox!»). The GPU process, where
SwiftShader compiles and runs the shaders, has no seccomp policy: Chromium skips it
(«InitializeSandbox() called with multiple threads in process gpu-process»), and with
--gpu-sandbox-start-early it applies but SwiftShader's Vulkan fails to initialise
under it («Internal Vulkan error (-3)») and there is no WebGL at all. So that process
is held only by the user it runs as.
"""

from __future__ import annotations

import logging
import os
import pwd
import shutil
from pathlib import Path

CHROMIUM_ARGS = [
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--disable-sync",
]
BROWSER_USER = "nobody"  # Debian's account that owns no files
LAUNCHER = Path(__file__).with_name("chromium-unprivileged.sh")

log = logging.getLogger(__name__)


def chromium_path() -> str:
    path = os.environ.get("CHROMIUM_PATH") or shutil.which("chromium")
    if not path:
        raise RuntimeError("Chromium not found: install Debian's 'chromium' package or set CHROMIUM_PATH")
    return path


def launch(playwright, extra_args: tuple[str, ...] = (), unprivileged: bool = False):
    """A headless Chromium; `unprivileged`: as BROWSER_USER with Chromium's sandbox when this
    process is root. Otherwise without the sandbox (Playwright passes --no-sandbox): Chromium
    refuses it to root («Running as root without --no-sandbox is not supported»)."""
    args = [*CHROMIUM_ARGS, *extra_args]
    if unprivileged and os.geteuid() == 0:
        try:
            account = pwd.getpwnam(BROWSER_USER)
        except KeyError:
            raise RuntimeError(f"no user {BROWSER_USER!r} to run the grader's Chromium as") from None
        env = {
            **os.environ,
            "GRADER_BROWSER_UID": str(account.pw_uid),
            "GRADER_BROWSER_GID": str(account.pw_gid),
            "GRADER_BROWSER_EXECUTABLE": chromium_path(),
        }
        return playwright.chromium.launch(
            executable_path=str(LAUNCHER), args=args, env=env, chromium_sandbox=True, headless=True
        )
    if unprivileged:
        log.warning("not root, so Chromium runs as this process's own user (uid %d), who can read the solutions",
                    os.geteuid())
    return playwright.chromium.launch(executable_path=chromium_path(), args=args, chromium_sandbox=False, headless=True)
