#!/bin/sh
# Chromium as an unprivileged user, started by a Playwright driver that runs as root:
# server/grading/browser.py (launch(..., unprivileged=True)) passes this file as the executable,
# with GRADER_BROWSER_UID and GRADER_BROWSER_GID (whom to run as) and
# GRADER_BROWSER_EXECUTABLE (the real executable) in the environment. Every stage execs, so the
# browser keeps this process's id, its command line (the grader's marker) and the
# remote-debugging pipe's file descriptors 3 and 4.
set -eu

profile=
for arg in "$@"; do
    case "$arg" in
        --user-data-dir=*) profile=${arg#--user-data-dir=} ;;
    esac
done
if [ -z "$profile" ]; then
    echo "chromium-unprivileged.sh: no --user-data-dir (Playwright's launch passes one)" >&2
    exit 1
fi

# The driver made the profile directory as root (mode 0700): the user must own it to
# write it. It is also the user's HOME (fontconfig's cache, NSS's database), as the
# account has none, the XDG directories default to places under it, and the working
# directory (the caller's, /root say, may be closed to the user).
chown -R "$GRADER_BROWSER_UID:$GRADER_BROWSER_GID" "$profile"
cd "$profile"
export HOME="$profile"
unset XDG_CONFIG_HOME XDG_CACHE_HOME XDG_DATA_HOME XDG_STATE_HOME XDG_RUNTIME_DIR

# No capabilities left and no way back to them: no_new_privs makes setuid binaries and
# file capabilities inert (Chromium's namespace sandbox needs neither).
exec setpriv --reuid="$GRADER_BROWSER_UID" --regid="$GRADER_BROWSER_GID" --clear-groups \
    --inh-caps=-all --bounding-set=-all --no-new-privs -- "$GRADER_BROWSER_EXECUTABLE" "$@"
