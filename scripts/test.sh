#!/usr/bin/env bash
# The README's test command: installs what is missing, then runs formatting, lints and every test.
set -euo pipefail
cd "$(dirname "$0")/.."
# The set-up step's own detection, against fake root folders (no install needed).
# (Wrong answers go to stderr; the last line says how many.)
bash scripts/test-checks.sh | tail -1
bash scripts/setup-deps.sh --tests
source scripts/env.sh
# Tests that need the installed tools (wgpu adapter, ONNX Runtime, npm tools, models) fail instead
# of skipping (modnav_testkit); anything a test still reports skipped is logged here and counted.
export MODNAV_REQUIRE_TOOLS=1
mkdir -p target
export MODNAV_SKIP_LOG="$PWD/target/test-skips.log"
: > "$MODNAV_SKIP_LOG"
cargo fmt --all -- --check
# Clippy lints every workspace target while it is compiled for the tests: clippy-driver as the
# workspace's rustc (what `cargo clippy` runs, with codegen) with `-D warnings`, so one cold build
# both lints (= `cargo clippy --workspace --all-targets -- -D warnings`) and builds the tests.
RUSTC_WORKSPACE_WRAPPER="$(rustc --print sysroot)/bin/clippy-driver"
[ -x "$RUSTC_WORKSPACE_WRAPPER" ] || { echo "clippy not installed: rustup component add clippy" >&2; exit 1; }
export RUSTC_WORKSPACE_WRAPPER CLIPPY_ARGS="-D__CLIPPY_HACKERY__warnings__CLIPPY_HACKERY__"
cargo test --workspace --all-targets --no-run --quiet
cargo test --workspace 2>&1 | tee target/test-output.txt
# The sensor tests again on the other backend: Vulkan (lavapipe on CPU-only machines, where Auto
# picks llvmpipe through GL; on a GPU machine Auto is Vulkan already and this runs them on GL).
# (--workspace keeps the feature set of the run above, so nothing is rebuilt.)
other=vulkan
if vulkaninfo --summary 2>/dev/null | grep -q "PHYSICAL_DEVICE_TYPE_\(DISCRETE\|INTEGRATED\|VIRTUAL\)_GPU"; then other=gl; fi
MODNAV_BACKEND=$other cargo test --workspace --test sensors 2>&1 | tee -a target/test-output.txt
# The Python package (crates/py + python/): maturin builds it in the dev profile (sharing the build
# above), it goes into the test venv, and pytest runs python/tests against the same binary.
rm -f target/wheels/modnav-*.whl
(cd python && ../.tools/pyvenv/bin/maturin build --quiet --profile dev --out ../target/wheels 2>&1 | tail -1)
.tools/pyvenv/bin/pip install -q --disable-pip-version-check --force-reinstall --no-deps target/wheels/modnav-0.1.0-*.whl
MODNAV_BIN="$PWD/target/debug/modnav" .tools/pyvenv/bin/python -m pytest -q -rs python/tests 2>&1 | tee -a target/test-output.txt
# One closing line for CI readers.
python3 - <<'PY'
import re
p = f = pyskips = 0
for line in open("target/test-output.txt", encoding="utf-8", errors="replace"):
    m = re.match(r"test result: \w+\. (\d+) passed; (\d+) failed", line)
    if m:
        p += int(m.group(1)); f += int(m.group(2))
    # pytest's last line: "5 passed in 4.8s", "1 failed, 4 passed, 1 skipped in 5.0s".
    if re.match(r"^=*\s*\d+ (passed|failed|skipped|error)", line) and re.search(r" in [\d.]+s", line):
        counts = dict((k, int(n)) for n, k in re.findall(r"(\d+) (passed|failed|skipped|errors?)", line))
        p += counts.get("passed", 0); f += counts.get("failed", 0) + counts.get("error", 0) + counts.get("errors", 0)
        pyskips = counts.get("skipped", 0)
skips = [l for l in open("target/test-skips.log", encoding="utf-8", errors="replace") if l.startswith("SKIPPED")]
skips += [f"SKIPPED {n} pytest test(s) (see pytest's -rs lines above)\n" for n in [pyskips] if n]
print(f"{p} passed, {f} failed, {len(skips)} skipped")
for l in skips:
    print("  " + l.rstrip())
PY
