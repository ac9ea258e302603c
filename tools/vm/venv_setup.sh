#!/bin/bash
# Creates the venv DIR (default build/venv) with tools/vm/requirements.txt and
# the tree's python-can interface python/lindy_can (editable, so a change to
# its code needs no reinstall), from Debian's /usr/bin/python3 so that the
# same interpreter runs inside the VM (the guest's PATH has no pyenv).
# Cached: reinstalls only when the requirements file or lindy_can's
# pyproject.toml is newer than the venv's stamp, or lindy_can is not this
# tree's (a venv copied from another checkout).
set -u
DIR=${1:-build/venv}
HERE=$(cd "$(dirname "$0")" && pwd)
REQ=$HERE/requirements.txt
LCAN=$(cd "$HERE/../../python/lindy_can" && pwd -P)
die() { echo "vm: venv setup failed: $*" >&2; exit 1; }
[ -x /usr/bin/python3 ] || die "/usr/bin/python3 missing (Debian package python3)"
STAMP=$DIR/.lindy-requirements
# lindy_can must come from this tree and be python-can's interface "lindy".
lindy_can_ok() {
    "$DIR/bin/python" - "$LCAN" <<'PY' 2>/dev/null
import os, sys
import canopen, can, lindy_can
from can.interfaces import BACKENDS
sys.exit(0 if os.path.dirname(os.path.dirname(os.path.realpath(lindy_can.__file__))) == sys.argv[1]
         and BACKENDS.get("lindy") == ("lindy_can.bus", "LindyBus") else 1)
PY
}
if [ -f "$STAMP" ] && [ ! "$REQ" -nt "$STAMP" ] && [ ! "$LCAN/pyproject.toml" -nt "$STAMP" ] && lindy_can_ok; then
    exit 0
fi
if [ ! -x "$DIR/bin/python" ]; then
    /usr/bin/python3 -m venv "$DIR" || die "python3 -m venv $DIR failed (Debian package python3-venv)"
fi
"$DIR/bin/python" -m pip install -q -r "$REQ" || die "pip install -r $REQ failed"
"$DIR/bin/python" -c 'import canopen, can' || die "canopen or python-can not importable after the install"
"$DIR/bin/python" -m pip install -q -e "$LCAN" || die "pip install -e $LCAN failed"
lindy_can_ok || die "lindy_can from $LCAN not registered as python-can's interface 'lindy' after the install"
touch "$STAMP"
echo "vm: venv $DIR: $("$DIR/bin/python" -m pip list 2>/dev/null | grep -iE '^(canopen|python-can|lindy-can) ' | tr -s ' ' | paste -sd, -)"
