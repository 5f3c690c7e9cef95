"""Where the project's files are: the checkout, the site's `web/` folder and the server's
shared templates and message catalog. The lowest module of all: every package may read it."""

from __future__ import annotations

from pathlib import Path

SERVER_DIR = Path(__file__).resolve().parent.parent
ROOT = SERVER_DIR.parent
WEB_DIR = ROOT / "web"
NODE_MODULES = ROOT / "node_modules"
BUILD_DIR = ROOT / "build"  # made by scripts/setup.sh, not in git
TEMPLATES_DIR = SERVER_DIR / "templates"  # every package's pages extend base.html
MESSAGES_PATH = SERVER_DIR / "messages.toml"  # the one message catalog, Spanish and English
