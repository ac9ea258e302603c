#!/bin/bash
# Runs one command inside the SocketCAN test VM made by tools/vm/vm_setup.sh
# and exits with its status.
#
#   tools/vm/run_vm.sh [-d VMDIR] [-o OUTDIR] [-t TIMEOUT_S] CMD [ARGS...]
#
# The guest sees the host's / read-only (with an in-memory overlay, so writes
# succeed and vanish) and OUTDIR read-write at the same path; it has vcan0 up
# and a multicast route on lo. CMD runs as root in the host's current folder,
# with PATH reset and the LINDY_* variables of this environment.
#
# Exit status: CMD's (0..119); 120 the VM's init failed (it says why);
# 124 TIMEOUT_S reached (default 300); 125 the guest stopped without
# reporting (kernel panic); 126 qemu could not start.
set -u
VMDIR=build/vm
OUTDIR=
TMO=300
usage() { echo "usage: $0 [-d VMDIR] [-o OUTDIR] [-t TIMEOUT_S] CMD [ARGS...]" >&2; exit 2; }
while getopts "d:o:t:" o; do
    case $o in
        d) VMDIR=$OPTARG ;;
        o) OUTDIR=$OPTARG ;;
        t) TMO=$OPTARG ;;
        *) usage ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 1 ] || usage
fail() { echo "run_vm: $*" >&2; exit 126; }

command -v qemu-system-x86_64 >/dev/null || fail "qemu-system-x86_64 not found (make deps installs qemu-system-x86)"
for f in vmlinux initramfs.cpio.gz; do
    [ -s "$VMDIR/$f" ] || fail "$VMDIR/$f missing: run 'make vm' first"
done
VMDIR=$(cd "$VMDIR" && pwd)
[ -n "$OUTDIR" ] || OUTDIR=$VMDIR/out
mkdir -p "$OUTDIR" || fail "cannot create $OUTDIR"
OUTDIR=$(cd "$OUTDIR" && pwd)
case "$OUTDIR" in *[[:space:]]*) fail "the output folder's path must not contain spaces: $OUTDIR" ;; esac

# The command file: the kernel command line cannot carry arguments with spaces.
CMDFILE=$OUTDIR/.vm-cmd.sh
STATUSFILE=$OUTDIR/.vm-status
rm -f "$STATUSFILE"
{
    echo "cd $(printf %q "$PWD") || exit 119"
    while IFS='=' read -r k _; do
        case "$k" in LINDY_*) printf 'export %s=%q\n' "$k" "${!k}" ;; esac
    done < <(env)
    printf 'exec'
    printf ' %q' "$@"
    echo
} >"$CMDFILE" || fail "cannot write $CMDFILE"

# TCG: this host's /dev/kvm is PVM, which cannot run a stock kernel. One
# vCPU in single-threaded TCG is as fast as more here; -nic none skips the
# iPXE ROM; the isa-debug-exit port carries the exit status.
timeout --foreground "$TMO" qemu-system-x86_64 -M pc -accel tcg,thread=single,tb-size=64 -cpu max \
    -m "${LINDY_VM_MEM:-768M}" -smp 1 -display none -monitor none -serial stdio -no-reboot -nic none \
    -kernel "$VMDIR/vmlinux" -initrd "$VMDIR/initramfs.cpio.gz" \
    -append "console=ttyS0 quiet panic=-1 mitigations=off cryptomgr.notests lindy_cmd=$CMDFILE lindy_out=$OUTDIR" \
    -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
    -virtfs "local,path=$OUTDIR,mount_tag=out,security_model=none" \
    -device isa-debug-exit,iobase=0xf4,iosize=0x04 </dev/null
q=$?
[ $q -eq 124 ] && { echo "run_vm: timed out after ${TMO} s" >&2; exit 124; }
[ $q -eq 0 ] && { echo "run_vm: the guest stopped without reporting a status (kernel panic?)" >&2; exit 125; }
if [ $((q & 1)) -eq 1 ] && [ $q -lt 256 ]; then
    rc=$((q >> 1))
    # init writes the status before it powers off; without it qemu itself failed.
    [ -s "$STATUSFILE" ] || [ $rc -eq 120 ] || fail "qemu failed (exit status $q) before the guest reported"
    exit $rc
fi
fail "qemu failed (exit status $q)"
