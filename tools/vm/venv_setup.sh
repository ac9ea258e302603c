#!/bin/bash
# Creates the venv DIR (default build/venv) with tools/vm/requirements.txt,
# from Debian's /usr/bin/python3 so that the same interpreter runs inside the
# VM (the guest's PATH has no pyenv). Cached: reinstalls only when the
# requirements file is newer than the venv's stamp.
set -u
DIR=${1:-build/venv}
HERE=$(cd "$(dirname "$0")" && pwd)
REQ=$HERE/requirements.txt
die() { echo "vm: venv setup failed: $*" >&2; exit 1; }
[ -x /usr/bin/python3 ] || die "/usr/bin/python3 missing (Debian package python3)"
STAMP=$DIR/.lindy-requirements
if [ -f "$STAMP" ] && [ ! "$REQ" -nt "$STAMP" ] && "$DIR/bin/python" -c 'import canopen, can' 2>/dev/null; then
    exit 0
fi
if [ ! -x "$DIR/bin/python" ]; then
    /usr/bin/python3 -m venv "$DIR" || die "python3 -m venv $DIR failed (Debian package python3-venv)"
fi
"$DIR/bin/python" -m pip install -q -r "$REQ" || die "pip install -r $REQ failed"
"$DIR/bin/python" -c 'import canopen, can' || die "canopen or python-can not importable after the install"
touch "$STAMP"
echo "vm: venv $DIR: $("$DIR/bin/python" -m pip list 2>/dev/null | grep -iE '^(canopen|python-can) ' | tr -s ' ' | paste -sd, -)"
