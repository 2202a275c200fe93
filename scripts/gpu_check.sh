#!/usr/bin/env bash
# What a GPU machine should run for a release: the kernels' CUDA tests, the step's
# timings (each form beside a baseline in the same run), an ncu view, then the whole
# suite, the CPU/GPU agreement and the batched and coupled timings.
#
# Physics: none new; it runs the project's tests and benchmarks on cuda:0.
#
#   bash scripts/gpu_check.sh step [BASELINE_DIR]   # ~6 min: tests of the GPU forms,
#                                                   # bench_step --huge, ncu if present
#   bash scripts/gpu_check.sh suite                 # ~7 min: the whole suite, compare_devices
#   bash scripts/gpu_check.sh extras                # ~5 min: --batch 1,8,32, --aeroelastic,
#                                                   # bench_flutter serial against batched
#
# Files go to $OUT (the device tool's returned folder) or ./gpu-out. Warp must be
# importable (on the lent machines: ../shared/tools/gpu-warp.sh's pieces installed to
# /tmp/site). BASELINE_DIR: a folder holding an earlier release's `aerowarp` package
# (e.g. made here by `git archive v0.4.1 aerowarp | tar -x -C .gpu/bench_old` and
# carried), timed by the same bench_step.py for the same-run baseline. The suite's
# packages that the lent machines lack (ambiance, dask, distributed, partd, locket, tblib,
# tornado, zict, meshio, pyevtk) travel as wheels in ./.whl (the device tool's README says
# how to download them here); `suite` installs them to /tmp/site when the folder is there.
set -uo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-$PWD/gpu-out}
mkdir -p "$out"
export PYTHONPATH=/tmp/site:$PWD${PYTHONPATH:+:$PYTHONPATH}
export WARP_CACHE_PATH=${WARP_CACHE_PATH:-/tmp/warp-cache}
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
FORMS="thomas lines,auto partition,partition xyz 16,residual regs 64,residual regs 96,unchunked lines,z in place"
case "${1:-step}" in
step)
    timeout 150 python -m pytest -q -x tests/test_tridiag.py tests/test_march.py \
        tests/test_tsp_kernels.py tests/test_kernels_numpy.py tests/test_batch.py 2>&1 | tail -2
    timeout 330 python scripts/bench_step.py --devices cuda:0 --huge --forms "$FORMS" \
        > "$out/step.txt" 2>&1
    grep -E "grid |graph replay" "$out/step.txt"
    if [ -n "${2:-}" ]; then
        PYTHONPATH=/tmp/site:$PWD/$2 timeout 120 python scripts/bench_step.py --devices cuda:0 \
            --forms "thomas lines" > "$out/step_baseline.txt" 2>&1
        grep -E "grid |graph replay" "$out/step_baseline.txt"
    fi
    ncu=$(command -v ncu || ls /usr/local/cuda*/bin/ncu /opt/nvidia/nsight-compute*/ncu 2>/dev/null | head -1)
    if [ -n "$ncu" ] && [ "$SECONDS" -lt 480 ]; then
        timeout $((570 - SECONDS)) "$ncu" -k "regex:residual|thomas|wake|update|transpose" \
            --launch-skip 120 --launch-count 9 --section SpeedOfLight --section Occupancy \
            --section LaunchStats --section MemoryWorkloadAnalysis \
            python scripts/bench_step.py --devices cuda:0 --ncu-target > "$out/ncu.txt" 2>&1
        grep -E "Duration|Achieved Occupancy|DRAM Throughput" "$out/ncu.txt" | head -40
    fi
    ;;
suite)
    if [ -d .whl ]; then
        python3 -m pip install -q --no-index --no-deps --no-compile --target /tmp/site .whl/*.whl
    fi
    par=""
    python -c "import xdist" 2>/dev/null && par="-n 4"
    timeout 450 python -m pytest -q -rs $par tests > "$out/suite.txt" 2>&1
    tail -3 "$out/suite.txt"
    timeout 90 python scripts/compare_devices.py > "$out/compare_devices.txt" 2>&1
    tail -6 "$out/compare_devices.txt"
    ;;
extras)
    timeout 150 python scripts/bench_step.py --devices cuda:0 --batch 1,8,32 > "$out/batch.txt" 2>&1
    tail -6 "$out/batch.txt"
    timeout 100 python scripts/bench_step.py --devices cuda:0 --aeroelastic > "$out/aeroelastic.txt" 2>&1
    tail -6 "$out/aeroelastic.txt"
    timeout 300 python scripts/bench_flutter.py --device cuda:0 --workers 1 --batch 1,8 \
        > "$out/flutter.txt" 2>&1
    tail -8 "$out/flutter.txt"
    ;;
*)
    echo "usage: $0 step [BASELINE_DIR] | suite | extras" >&2
    exit 2
    ;;
esac
