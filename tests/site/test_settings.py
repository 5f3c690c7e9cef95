"""Every REALISMO_* variable is a field of server/site/settings.py's Settings, with its type,
default and meaning: none is read anywhere else, docs/configuration.md's table of them is the one the
class makes, and a value out of its range stops the server naming the variable."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from server.site.paths import ROOT
from server.site.settings import CONFIGURATION_DOC, Settings, SettingsError, load_settings, variable, with_configuration_table

VARIABLE = re.compile(r"REALISMO_[A-Z_]*[A-Z]")
SETTINGS_FILE = ROOT / "server" / "site" / "settings.py"


def server_sources() -> list[Path]:
    return [path for path in sorted((ROOT / "server").rglob("*.py")) if path != SETTINGS_FILE]


def test_the_documented_table_is_the_one_the_settings_make():
    text = CONFIGURATION_DOC.read_text(encoding="utf-8")
    assert text == with_configuration_table(text), "docs/configuration.md's table is stale: python -m server.site.settings"


def test_every_variable_named_anywhere_is_a_setting():
    known = {variable(name) for name in Settings.model_fields}
    named = {}
    documents = [*sorted((ROOT / "docs").glob("*.md")), ROOT / "README.md"]
    for path in [*server_sources(), *documents, *sorted((ROOT / "tools").rglob("*.py")), ROOT / "scripts" / "setup.sh"]:
        for found in VARIABLE.findall(path.read_text(encoding="utf-8")):
            named.setdefault(found, path.relative_to(ROOT))
    assert {name: path for name, path in named.items() if name not in known} == {}


def test_no_module_but_the_settings_reads_the_environment_for_one():
    readers = [f"{path.relative_to(ROOT)}: {line.strip()}" for path in server_sources()
               for line in path.read_text(encoding="utf-8").splitlines()
               if re.search(r"os\.(environ|getenv)", line) and ("REALISMO" in line or "VARIABLE" in line)]
    assert readers == []


@pytest.mark.parametrize(("name", "value"), [
    ("REALISMO_MAX_PENDING", "three"), ("REALISMO_MAX_PENDING", "0"), ("REALISMO_MAX_QUEUE", "-5"),
    ("REALISMO_REFERENCE_CACHE_MB", "nan"), ("REALISMO_REFERENCE_CACHE_MB", "-1"),
    ("REALISMO_ANONYMOUS_SHARE", "2"), ("REALISMO_MAX_BODY_BYTES", "10"),
])
def test_a_value_out_of_its_range_names_its_variable_in_both_languages(monkeypatch, name, value):
    monkeypatch.setenv(name, value)
    with pytest.raises(SettingsError) as refused:
        load_settings()
    message = str(refused.value)
    assert name in message and "no es válida" in message and "is not valid" in message
    assert value not in message.replace(name, "")  # what was sent is not repeated (a secret's would be)


def test_an_empty_variable_is_an_unset_one(monkeypatch):
    for name in ("REALISMO_MAX_PENDING", "REALISMO_DATABASE", "REALISMO_SESSION_KEY", "REALISMO_DATA"):
        monkeypatch.setenv(name, "")
    settings = load_settings()
    assert (settings.max_pending, settings.database, settings.session_key) == (3, None, None)
    assert settings.data == ROOT / "data"


def test_the_modules_read_them_at_each_use(monkeypatch, tmp_path):
    from server.records.storage import data_dir
    from server.references.jobs import cache_limit

    monkeypatch.setenv("REALISMO_DATA", str(tmp_path))
    monkeypatch.setenv("REALISMO_REFERENCE_CACHE_MB", "1.5")
    assert (data_dir(), cache_limit()) == (tmp_path, 1.5 * 1024 * 1024)


def test_the_server_refuses_to_start_with_one_out_of_range(tmp_path):
    environment = {"PATH": "/usr/bin:/bin", "REALISMO_DATA": str(tmp_path), "REALISMO_MAX_QUEUE": "many"}
    started = subprocess.run([sys.executable, "-m", "server", "--port", "0"], cwd=ROOT, env=environment,
                             capture_output=True, text=True, timeout=120)
    assert started.returncode != 0 and "REALISMO_MAX_QUEUE" in started.stderr + started.stdout
