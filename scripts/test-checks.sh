#!/usr/bin/env bash
# Tests scripts/checks.sh (the set-up step's detection) against fake root folders: the files a
# fresh machine has, then the ones an install adds, found only the way their users find them.
# Run by scripts/test.sh; exits non-zero on the first wrong answer.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/checks.sh
fails=0
pass() { echo "ok   $*"; }
fail() { echo "FAIL $*" >&2; fails=$((fails + 1)); }
# expect found|missing DESCRIPTION COMMAND...: runs a check and compares its answer.
expect() {
  local want="$1" what="$2" out rc=0
  shift 2
  out=$("$@") || rc=$?
  if [ "$want" = found ] && [ "$rc" = 0 ]; then pass "$what: $out"
  elif [ "$want" = missing ] && [ "$rc" != 0 ]; then pass "$what: missing"
  else fail "$what: expected $want, got rc=$rc ${out:+($out)}"; fi
}

root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
# A 64-bit and a 32-bit ELF header are all clang-sys reads of a library before it loads it.
elf64() { mkdir -p "$(dirname "$1")"; printf '\177ELF\002\001\001' > "$1"; }
elf32() { mkdir -p "$(dirname "$1")"; printf '\177ELF\001\001\001' > "$1"; }
# A fake ldconfig: `-p` prints the linker's cache of the fake root (the files listed in $root/ld.cache).
mkdir -p "$root/bin"
cat > "$root/bin/ldconfig" <<EOF
#!/bin/sh
[ "\$1" = -p ] || exit 1
echo "\$(wc -l < "$root/ld.cache" 2>/dev/null || echo 0) libs found in cache \\\`/etc/ld.so.cache'"
[ -f "$root/ld.cache" ] || exit 0
while read -r f; do echo "	\$(basename "\$f") (libc6,x86-64) => \$f"; done < "$root/ld.cache"
EOF
chmod +x "$root/bin/ldconfig"
export CHECK_ROOT="$root" LDCONFIG="$root/bin/ldconfig" LLVM_CONFIG_PATH=/bin/false
unset LIBCLANG_PATH LD_LIBRARY_PATH LIBRARY_PATH VK_DRIVER_FILES VK_ICD_FILENAMES XDG_DATA_DIRS LIBGL_DRIVERS_PATH

ML="$root/usr/lib/x86_64-linux-gnu"
# A fresh machine of the project's kind: Clang's C++ library only (Debian's libclang-cpp14), in the
# multiarch folder and in the linker's cache.
elf64 "$ML/libclang-cpp.so.14"
elf64 "$root/usr/lib/llvm-14/lib/libclang-cpp.so.14"
echo "$ML/libclang-cpp.so.14" > "$root/ld.cache"
expect missing "libclang-cpp only (multiarch folder, llvm-14 folder, linker cache)" find_libclang
# What the fix installs (libclang1-14): libclang.so.1 in llvm-14's folder.
elf64 "$root/usr/lib/llvm-14/lib/libclang.so.1"
expect found "libclang.so.1 in /usr/lib/llvm-14/lib" find_libclang
expect missing "Clang's builtin headers not installed" libclang_headers "$root/usr/lib/llvm-14/lib/libclang.so.1"
mkdir -p "$root/usr/lib/llvm-14/lib/clang/14.0.6/include" && : > "$root/usr/lib/llvm-14/lib/clang/14.0.6/include/stddef.h"
expect found "Clang's builtin headers (libclang-common-14-dev)" libclang_headers "$root/usr/lib/llvm-14/lib/libclang.so.1"
# Through a symlink in the multiarch folder (Debian: libclang-14.so.1 -> ../llvm-14/lib/…).
ln -s ../llvm-14/lib/libclang.so.1 "$ML/libclang-14.so.1"
expect found "headers beside the symlink's target" libclang_headers "$ML/libclang-14.so.1"
rm -f "$ML/libclang-14.so.1" "$root/usr/lib/llvm-14/lib/libclang.so.1"
# A 32-bit library is not one a 64-bit bindgen can load.
elf32 "$ML/libclang.so.1"
expect missing "a 32-bit libclang.so.1" find_libclang
rm -f "$ML/libclang.so.1"
# Found only through the linker's cache (a folder clang-sys does not search): reported as such.
elf64 "$root/opt/llvm/lib/libclang-17.so.1"
echo "$root/opt/llvm/lib/libclang-17.so.1" >> "$root/ld.cache"
expect found "libclang-17.so.1 in the linker's cache only" find_libclang
[ "$(find_libclang)" = "ldconfig:$root/opt/llvm/lib/libclang-17.so.1" ] && pass "reported with ldconfig:" || fail "not reported with ldconfig:"
: > "$root/ld.cache"
# llvm-config's prefix (clang-sys runs it; LLVM_CONFIG_PATH names it).
elf64 "$root/opt/llvm18/lib/libclang.so"
printf '#!/bin/sh\necho %s\n' "$root/opt/llvm18" > "$root/bin/llvm-config" && chmod +x "$root/bin/llvm-config"
expect found "llvm-config --prefix's lib" env LLVM_CONFIG_PATH="$root/bin/llvm-config" bash -c 'source scripts/checks.sh; find_libclang'
# LD_LIBRARY_PATH and LIBRARY_PATH.
expect found "LD_LIBRARY_PATH" env LD_LIBRARY_PATH="/nowhere:$root/opt/llvm18/lib" bash -c 'source scripts/checks.sh; find_libclang'
expect found "LIBRARY_PATH" env LIBRARY_PATH="$root/opt/llvm18/lib" bash -c 'source scripts/checks.sh; find_libclang'
# LIBCLANG_PATH: a file, a folder; when set, nothing else is searched (as clang-sys).
expect found "LIBCLANG_PATH as a file" env LIBCLANG_PATH="$root/opt/llvm18/lib/libclang.so" bash -c 'source scripts/checks.sh; find_libclang'
expect found "LIBCLANG_PATH as a folder" env LIBCLANG_PATH="$root/opt/llvm18/lib" bash -c 'source scripts/checks.sh; find_libclang'
elf64 "$root/usr/local/lib/libclang.so"
expect missing "LIBCLANG_PATH at a folder with libclang-cpp only" env LIBCLANG_PATH="$root/usr/lib/llvm-14/lib" bash -c 'source scripts/checks.sh; find_libclang'
expect missing "LIBCLANG_PATH naming libclang-cpp" env LIBCLANG_PATH="$ML/libclang-cpp.so.14" bash -c 'source scripts/checks.sh; find_libclang'
expect found "a libclang.so in /usr/local/lib" find_libclang
rm -f "$root/usr/local/lib/libclang.so"

# The Vulkan loader and a driver: an ICD manifest whose library is gone does not count.
expect missing "no libvulkan.so.1" find_lib libvulkan.so.1
elf64 "$ML/libvulkan.so.1"
expect found "libvulkan.so.1" find_lib libvulkan.so.1
mkdir -p "$root/usr/share/vulkan/icd.d"
printf '{"file_format_version":"1.0.0","ICD":{"library_path":"/usr/lib/x86_64-linux-gnu/libvulkan_lvp.so","api_version":"1.3"}}' \
  > "$root/usr/share/vulkan/icd.d/lvp_icd.x86_64.json"
expect missing "lavapipe's manifest without its library" find_vulkan_driver
elf64 "$ML/libvulkan_lvp.so"
expect found "lavapipe's manifest and library" find_vulkan_driver
printf '{"ICD":{"library_path":"libnvidia-missing.so.1"}}' > "$root/icd.json"
expect missing "VK_DRIVER_FILES naming a manifest whose library is not loadable" env VK_DRIVER_FILES="$root/icd.json" bash -c 'source scripts/checks.sh; find_vulkan_driver'

# Mesa's GL through EGL: libglvnd's libEGL.so.1, Mesa's vendor manifest and library, the DRI driver.
expect missing "no libEGL.so.1" find_mesa_gl
elf64 "$ML/libEGL.so.1"
expect missing "libEGL.so.1 without Mesa's vendor manifest" find_mesa_gl
mkdir -p "$root/usr/share/glvnd/egl_vendor.d"
printf '{"file_format_version":"1.0.0","ICD":{"library_path":"libEGL_mesa.so.0"}}' > "$root/usr/share/glvnd/egl_vendor.d/50_mesa.json"
expect missing "Mesa's manifest without libEGL_mesa.so.0" find_mesa_gl
elf64 "$ML/libEGL_mesa.so.0"
expect missing "no swrast_dri.so (llvmpipe)" find_mesa_gl
elf64 "$ML/dri/swrast_dri.so"
expect found "libEGL.so.1, Mesa's vendor library and swrast_dri.so" find_mesa_gl

# This machine, as the set-up step sees it (informational: the set-up step itself fails when missing).
(unset CHECK_ROOT LDCONFIG LLVM_CONFIG_PATH; echo "this machine: libclang $(find_libclang || echo missing), Vulkan driver $(find_vulkan_driver || echo missing), GL $(find_mesa_gl || echo missing)")
if [ "$fails" != 0 ]; then
  echo "scripts/test-checks.sh: $fails check(s) answered wrongly" >&2
  exit 1
fi
echo "scripts/test-checks.sh: all checks answered as expected"
