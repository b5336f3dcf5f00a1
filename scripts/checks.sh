# Sourced by scripts/setup-deps.sh (and scripts/test-checks.sh): each function checks for the file
# or program that its user loads or runs, found the way that user finds it, never a neighbour's
# file. Each prints what it found (a path) on stdout and returns 0, or returns 1.
#
# CHECK_ROOT (default empty) prefixes every fixed system path the functions look at, so the tests
# can run them against a fake root folder. Paths that come from the environment (LIBCLANG_PATH,
# LD_LIBRARY_PATH, VK_DRIVER_FILES, …) or from programs (llvm-config, ldconfig) are taken as they
# are; the tests point them into the fake root. LDCONFIG and LLVM_CONFIG_PATH name the programs.

# The linker cache's entries as "NAME PATH" lines (`ldconfig -p`), empty when there is no ldconfig.
_ldconfig_entries() {
  local ld="${LDCONFIG:-}"
  if [ -z "$ld" ]; then
    ld=$(command -v ldconfig 2>/dev/null || true)
    [ -n "$ld" ] || { [ -x /sbin/ldconfig ] && ld=/sbin/ldconfig; } || { [ -x /usr/sbin/ldconfig ] && ld=/usr/sbin/ldconfig; } || true
  fi
  [ -n "$ld" ] || return 0
  "$ld" -p 2>/dev/null | sed -n 's/^[[:space:]]*\([^[:space:]]*\) (.*) => \(.*\)$/\1 \2/p'
}

# _split_path ARRAY VALUE: appends VALUE's colon-separated parts to the array named ARRAY.
_split_path() {
  local -n _into="$1"
  local _parts=()
  [ -n "$2" ] && IFS=: read -ra _parts <<< "$2"
  _into+=("${_parts[@]}")
}

# True when FILE starts with the ELF header of a 64-bit object (clang-sys checks the ELF class).
_elf64() {
  [ -f "$1" ] || return 1
  [ "$(head -c 5 "$1" 2>/dev/null | od -An -tx1 | tr -d ' \n')" = 7f454c4602 ]
}

# The file names clang-sys accepts for libclang when bindgen loads it at run time (bindgen's
# default `runtime` feature): libclang.so, libclang-*.so, libclang.so.*, libclang-*.so.*, but never
# a name containing "-cpp." (libclang-cpp, Clang's C++ library, is not the C API bindgen calls).
_libclang_name() {
  case "$1" in
    *-cpp.*) return 1 ;;
    libclang.so | libclang-*.so | libclang.so.* | libclang-*.so.*) return 0 ;;
    *) return 1 ;;
  esac
}

# Prints the first valid libclang in DIR (one directory, no recursion).
_libclang_in() {
  local dir="$1" f
  [ -d "$dir" ] || return 1
  for f in "$dir"/libclang*; do
    [ -e "$f" ] || continue
    _libclang_name "$(basename "$f")" || continue
    _elf64 "$f" || continue
    echo "$f"
    return 0
  done
  return 1
}

# find_libclang: the libclang bindgen (clang-sys) would load, searched as clang-sys searches —
# LIBCLANG_PATH (a file or a folder; when set, nothing else is searched), `llvm-config --prefix`'s
# bin/lib/lib64, LD_LIBRARY_PATH, LIBRARY_PATH, then the folders /usr/local/llvm*/lib*,
# /usr/local/lib*{,/*,/*/*}, /usr/lib*{,/*,/*/*} — and finally the linker's cache (`ldconfig -p`),
# which clang-sys does not read: a libclang found only there is printed with "ldconfig:" before it
# so that the caller can hand it to clang-sys as LIBCLANG_PATH.
find_libclang() {
  local r="${CHECK_ROOT:-}" d p prefix
  if [ -n "${LIBCLANG_PATH:-}" ]; then
    if [ -f "$LIBCLANG_PATH" ]; then
      _libclang_name "$(basename "$LIBCLANG_PATH")" && _elf64 "$LIBCLANG_PATH" && { echo "$LIBCLANG_PATH"; return 0; }
      return 1
    fi
    _libclang_in "$LIBCLANG_PATH"
    return
  fi
  if prefix=$("${LLVM_CONFIG_PATH:-llvm-config}" --prefix 2>/dev/null) && [ -n "$prefix" ]; then
    for d in "$prefix/bin" "$prefix/lib" "$prefix/lib64"; do
      _libclang_in "$d" && return 0
    done
  fi
  local dirs=()
  _split_path dirs "${LD_LIBRARY_PATH:-}"
  _split_path dirs "${LIBRARY_PATH:-}"
  for d in "${dirs[@]}"; do
    [ -n "$d" ] && _libclang_in "$d" && return 0
  done
  shopt -s nullglob
  for d in "$r"/usr/local/llvm*/lib* "$r"/usr/local/lib*/*/* "$r"/usr/local/lib*/* "$r"/usr/local/lib* \
    "$r"/usr/lib*/*/* "$r"/usr/lib*/* "$r"/usr/lib*; do
    [ -d "$d" ] && _libclang_in "$d" && { shopt -u nullglob; return 0; }
  done
  shopt -u nullglob
  while read -r name p; do
    _libclang_name "$name" && _elf64 "$p" && { echo "ldconfig:$p"; return 0; }
  done < <(_ldconfig_entries)
  return 1
}

# libclang_headers LIB: true when Clang's builtin headers (stddef.h, which Recast's headers
# include) are where libclang looks for them: clang/<version>/include in the folder it was loaded
# from, or in its real file's folder (Debian: libclang-common-N-dev, a dependency of libclang-dev).
libclang_headers() {
  local lib real dir h
  lib="${1#ldconfig:}"
  real=$(readlink -f "$lib" 2>/dev/null || echo "$lib")
  for dir in "$(dirname "$lib")" "$(dirname "$real")"; do
    for h in "$dir"/clang/*/include/stddef.h; do
      [ -f "$h" ] && { echo "$h"; return 0; }
    done
  done
  return 1
}

# find_lib NAME: a shared library as the dynamic loader finds it for dlopen(NAME) — LD_LIBRARY_PATH,
# the linker's cache, then the default folders (/lib, /usr/lib and their multiarch folders).
find_lib() {
  local want="$1" r="${CHECK_ROOT:-}" d name p
  local dirs=()
  _split_path dirs "${LD_LIBRARY_PATH:-}"
  for d in "${dirs[@]}"; do
    [ -n "$d" ] && [ -e "$d/$want" ] && { echo "$d/$want"; return 0; }
  done
  while read -r name p; do
    [ "$name" = "$want" ] && [ -e "$p" ] && { echo "$p"; return 0; }
  done < <(_ldconfig_entries)
  shopt -s nullglob
  for d in "$r"/lib/*-linux-gnu "$r"/usr/lib/*-linux-gnu "$r"/lib64 "$r"/usr/lib64 "$r"/lib "$r"/usr/lib; do
    [ -e "$d/$want" ] && { shopt -u nullglob; echo "$d/$want"; return 0; }
  done
  shopt -u nullglob
  return 1
}

# The "library_path" of a Vulkan ICD or glvnd vendor manifest (JSON), without a JSON parser.
_manifest_library() {
  tr -d '\n' < "$1" | sed -n 's/.*"library_path"[[:space:]]*:[[:space:]]*"\([^"]*\)".*/\1/p'
}

# True when a manifest's library can be loaded: an absolute path that exists, a path relative to
# the manifest, or a bare name the loader finds (find_lib).
_manifest_library_loads() {
  local m="$1" lib
  lib=$(_manifest_library "$m")
  [ -n "$lib" ] || return 1
  case "$lib" in
    /*) [ -e "${CHECK_ROOT:-}$lib" ] ;;
    */*) [ -e "$(dirname "$m")/$lib" ] ;;
    *) find_lib "$lib" >/dev/null ;;
  esac
}

# find_vulkan_driver: a Vulkan driver the Vulkan loader (libvulkan.so.1, which wgpu loads) would
# use: an ICD manifest from VK_DRIVER_FILES / VK_ICD_FILENAMES, else from the loader's folders
# (/etc/vulkan/icd.d, /usr/local/share/vulkan/icd.d, /usr/share/vulkan/icd.d and
# $XDG_DATA_DIRS/vulkan/icd.d), whose driver library exists — a manifest left behind by a removed
# driver does not count.
find_vulkan_driver() {
  local r="${CHECK_ROOT:-}" m d files=() list="${VK_DRIVER_FILES:-${VK_ICD_FILENAMES:-}}"
  if [ -n "$list" ]; then
    _split_path files "$list"
  else
    local dirs=("$r"/etc/vulkan/icd.d "$r"/usr/local/share/vulkan/icd.d "$r"/usr/share/vulkan/icd.d) data=()
    _split_path data "${XDG_DATA_DIRS:-}"
    for d in "${data[@]}"; do [ -n "$d" ] && dirs+=("$d/vulkan/icd.d"); done
    shopt -s nullglob
    for d in "${dirs[@]}"; do files+=("$d"/*.json); done
    shopt -u nullglob
  fi
  for m in "${files[@]}"; do
    [ -f "$m" ] && _manifest_library_loads "$m" && { echo "$m"; return 0; }
  done
  return 1
}

# find_mesa_gl: what wgpu's GL backend loads for llvmpipe: libglvnd's libEGL.so.1, a glvnd EGL
# vendor manifest for Mesa whose library (libEGL_mesa.so.0) loads, and Mesa's software DRI driver
# (swrast_dri.so, which holds llvmpipe). Prints the driver's path.
find_mesa_gl() {
  local r="${CHECK_ROOT:-}" m ok=1 d
  find_lib libEGL.so.1 >/dev/null || return 1
  shopt -s nullglob
  for m in "$r"/etc/glvnd/egl_vendor.d/*.json "$r"/usr/share/glvnd/egl_vendor.d/*.json; do
    grep -q 'EGL_mesa' "$m" && _manifest_library_loads "$m" && { ok=0; break; }
  done
  [ "$ok" = 0 ] || { shopt -u nullglob; return 1; }
  for d in "${LIBGL_DRIVERS_PATH:-/nonexistent}" "$r"/usr/lib/*-linux-gnu/dri "$r"/usr/lib64/dri "$r"/usr/lib/dri; do
    [ -f "$d/swrast_dri.so" ] && { shopt -u nullglob; echo "$d/swrast_dri.so"; return 0; }
  done
  shopt -u nullglob
  return 1
}

# find_program NAME...: the first NAME that runs (a PATH entry that is an executable file).
find_program() {
  local p
  for p in "$@"; do
    command -v "$p" 2>/dev/null && return 0
  done
  return 1
}
