#!/bin/bash
# Prepares the SocketCAN test VM in DIR (default build/vm), for tools/vm/run_vm.sh:
#
#   DIR/linux-image-*.deb   the Debian kernel package that linux-image-amd64 depends on
#                           today (resolved here, fetched with apt-get download)
#   DIR/kernel/             its files, with a modules.dep made by busybox depmod
#   DIR/vmlinux             the uncompressed kernel: qemu boots it through its PVH
#                           entry, which skips the xz decompression (2.5 s under TCG)
#   DIR/initramfs.cpio.gz   busybox-static, the modules in load order, tools/vm/init
#   DIR/kernel-version      the uname -r of that kernel
#
# Every step is cached: a second run with the same kernel version and the same
# init only re-checks. Fails with the reason when a tool or a module is missing.
set -u
DIR=${1:-build/vm}
HERE=$(cd "$(dirname "$0")" && pwd)
die() { echo "vm: make vm failed: $*" >&2; exit 1; }

for t in qemu-system-x86_64:qemu-system-x86 cpio:cpio xz:xz-utils dpkg:dpkg apt-get:apt apt-cache:apt \
         readelf:binutils gzip:gzip; do
    command -v "${t%%:*}" >/dev/null 2>&1 || die "${t%%:*} not found (Debian package ${t#*:}; make deps installs it)"
done
BUSYBOX=/bin/busybox
[ -x "$BUSYBOX" ] || die "$BUSYBOX not found (Debian package busybox-static; make deps installs it)"
file_is_static() { ! readelf -l "$1" 2>/dev/null | grep -q 'Requesting program interpreter'; }
file_is_static "$BUSYBOX" || die "$BUSYBOX is dynamically linked; the initramfs needs busybox-static"

mkdir -p "$DIR" || die "cannot create $DIR"
DIR=$(cd "$DIR" && pwd)
cd "$DIR" || die "cannot enter $DIR"

# The kernel: whatever linux-image-amd64 depends on now, not a pinned version.
PKG=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')
[ -n "$PKG" ] || die "apt-cache depends linux-image-amd64 names no kernel package (run apt-get update?)"
KVER=${PKG#linux-image-}
DEB=$(ls "${PKG}"_*_amd64.deb 2>/dev/null | head -1)
if [ -z "$DEB" ]; then
    echo "vm: fetching $PKG"
    # apt-get download warns that _apt cannot write here when run as root: harmless.
    apt-get download "$PKG" >apt-download.log 2>&1 || { cat apt-download.log >&2; die "apt-get download $PKG failed"; }
    DEB=$(ls "${PKG}"_*_amd64.deb 2>/dev/null | head -1)
    [ -n "$DEB" ] || die "apt-get download $PKG left no .deb in $DIR"
fi
MODROOT=kernel/lib/modules/$KVER
if [ ! -f "$MODROOT/modules.dep" ] || [ "$DEB" -nt "$MODROOT/modules.dep" ]; then
    echo "vm: unpacking $DEB"
    rm -rf kernel
    dpkg -x "$DEB" kernel || die "dpkg -x $DEB failed"
    # The .deb has no modules.dep (depmod makes it at install) and kmod is not needed here.
    "$BUSYBOX" depmod -b kernel "$KVER" || die "busybox depmod for $KVER failed"
fi
VMLINUZ=kernel/boot/vmlinuz-$KVER
[ -f "$VMLINUZ" ] || die "$VMLINUZ missing from $DEB"
if [ ! -s vmlinux ] || [ "$VMLINUZ" -nt vmlinux ]; then
    off=$(grep -abo "$(printf '\3757zXZ')" "$VMLINUZ" | head -1 | cut -d: -f1)
    [ -n "$off" ] || die "no xz stream in $VMLINUZ (kernel not xz-compressed?)"
    tail -c +$((off + 1)) "$VMLINUZ" | xz -dc --single-stream >vmlinux.tmp 2>/dev/null
    readelf -n vmlinux.tmp 2>/dev/null | grep -q '0x00000012\|PHYS32_ENTRY' ||
        die "the vmlinux extracted from $VMLINUZ has no PVH entry note; qemu cannot boot it directly"
    mv vmlinux.tmp vmlinux
fi

# Modules, dependencies first. busybox's modules.dep is not in topological
# order, so the order is explicit; the names are checked against it.
MODS="
drivers/virtio/virtio_ring
drivers/virtio/virtio
drivers/virtio/virtio_pci_modern_dev
drivers/virtio/virtio_pci_legacy_dev
drivers/virtio/virtio_pci
fs/netfs/netfs
fs/fscache/fscache
net/9p/9pnet
net/9p/9pnet_virtio
fs/9p/9p
fs/overlayfs/overlay
drivers/net/can/dev/can-dev
drivers/net/can/vcan
net/can/can
net/can/can-raw
net/can/can-bcm
net/sched/sch_tbf
"
K=$MODROOT/kernel
STAGE=initramfs
rm -rf "$STAGE"
mkdir -p "$STAGE"/bin "$STAGE"/proc "$STAGE"/sys "$STAGE"/dev "$STAGE"/tmp "$STAGE"/mnt/host "$STAGE"/mnt/root \
    "$STAGE"/mods || die "cannot create $DIR/$STAGE"
cp "$BUSYBOX" "$STAGE"/bin/busybox
i=0
for m in $MODS; do
    i=$((i + 1))
    n=$(printf '%02d' $i)
    src=$K/$m.ko
    dst=$STAGE/mods/$n-$(basename "$m").ko
    # Copied, not stripped: strip drops the module signature and the kernel taints.
    if [ -f "$src" ]; then cp "$src" "$dst"
    elif [ -f "$src.xz" ]; then xz -dc "$src.xz" >"$dst"
    else die "kernel module $m.ko not in $DEB"; fi
done
cp "$HERE/init" "$STAGE"/init && chmod 755 "$STAGE"/init || die "cannot install $HERE/init"
(cd "$STAGE" && find . | cpio -o -H newc --quiet) | gzip -1 >initramfs.cpio.gz.tmp || die "cpio of the initramfs failed"
mv initramfs.cpio.gz.tmp initramfs.cpio.gz
echo "$KVER" >kernel-version
echo "vm: ready in $DIR: kernel $KVER ($(basename "$DEB")), $(echo $MODS | wc -w) modules," \
     "initramfs $(stat -c %s initramfs.cpio.gz) bytes"
