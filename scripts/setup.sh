#!/usr/bin/env bash
# Idempotent set-up shared by serve.sh, test.sh and bench.sh: a virtual environment
# with the Python dependencies, the npm front-end libraries and, when asked for
# (--browser), Debian's Chromium and (--postgres) Debian's PostgreSQL, which the tests
# start on a folder of their own. Each step is skipped when its inputs are unchanged.
set -euo pipefail
cd "$(dirname "$0")/.."

want_browser=0
want_postgres=0
for option in "$@"; do
    case "$option" in
        --browser) want_browser=1 ;;
        --postgres) want_postgres=1 ;;
        *) echo "setup: unknown option $option" >&2; exit 2 ;;
    esac
done

python_bin=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
    echo "setup: creating .venv"
    "$python_bin" -m venv .venv
fi

stamp() { cat "$@" | sha256sum | cut -d' ' -f1; }

py_stamp=$(stamp pyproject.toml)
if [ "$(cat .venv/.installed 2>/dev/null)" != "$py_stamp" ]; then
    echo "setup: installing Python dependencies"
    .venv/bin/python -m pip install --quiet --upgrade pip
    .venv/bin/python -m pip install --quiet -e ".[test,bench,postgres]"
    echo "$py_stamp" > .venv/.installed
fi

js_stamp=$(stamp package.json package-lock.json)
if [ "$(cat node_modules/.installed 2>/dev/null)" != "$js_stamp" ]; then
    echo "setup: installing npm dependencies"
    # swagger-ui-dist depends on @scarf/scarf, whose install script reports downloads: not ours to send.
    SCARF_ANALYTICS=false npm ci --no-audit --no-fund --loglevel=error
    echo "$js_stamp" > node_modules/.installed
fi

# The exercises' code editor: CodeMirror bundled into one ES module (served at /vendor/editor/).
editor_stamp=$(stamp package-lock.json web/js/editor/entry.js)
if [ ! -f build/editor/codemirror.mjs ] || [ "$(cat build/editor.stamp 2>/dev/null)" != "$editor_stamp" ]; then
    echo "setup: bundling the GLSL editor"
    node_modules/.bin/esbuild web/js/editor/entry.js --bundle --format=esm --minify --log-level=warning \
        --outfile=build/editor/codemirror.mjs
    echo "$editor_stamp" > build/editor.stamp
fi

if [ "$want_browser" = 1 ] && [ -z "${CHROMIUM_PATH:-}" ] && ! command -v chromium >/dev/null; then
    echo "setup: installing Debian's chromium"
    sudo_cmd=""
    [ "$(id -u)" != 0 ] && sudo_cmd="sudo"
    $sudo_cmd apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq chromium >/dev/null
fi

if [ "$want_postgres" = 1 ] && ! command -v pg_ctl >/dev/null && ! ls /usr/lib/postgresql/*/bin/pg_ctl >/dev/null 2>&1; then
    echo "setup: installing Debian's postgresql (the tests start their own server; without it they use SQLite only)"
    sudo_cmd=""
    [ "$(id -u)" != 0 ] && sudo_cmd="sudo"
    { $sudo_cmd apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq postgresql >/dev/null; } \
        || echo "setup: could not install postgresql: the PostgreSQL tests will be skipped" >&2
fi
