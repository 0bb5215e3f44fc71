#!/usr/bin/env bash
# Prints what places a numerical result: the CPU, the BLAS that
# libblas.so.3 resolves to, and the kernel family OpenBLAS chose on this
# CPU (or was told to use by OPENBLAS_CORETYPE). Solver iterate paths
# depend on all three, so a CI log without them cannot be compared with
# another machine's.
set -uo pipefail
echo "== machine"
echo "cpu: $(grep -m1 '^model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
echo "cores: $(nproc)"
flags=$(grep -m1 '^flags' /proc/cpuinfo | tr ' ' '\n' | grep -E '^(avx|avx2|avx512f|fma)$' | tr '\n' ' ')
echo "vector extensions: ${flags:-none}"
echo "OPENBLAS_CORETYPE: ${OPENBLAS_CORETYPE:-unset}"
if command -v update-alternatives >/dev/null; then
  update-alternatives --display libblas.so.3-x86_64-linux-gnu 2>/dev/null | head -3 || true
fi
blas=$(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3 2>/dev/null || true)
echo "libblas.so.3 -> ${blas:-missing}"
if [ -n "$blas" ] && command -v python3 >/dev/null; then
  python3 - "$blas" <<'EOF' || true
import ctypes, sys
lib = ctypes.CDLL(sys.argv[1])
try:
    lib.openblas_get_corename.restype = ctypes.c_char_p
    lib.openblas_get_config.restype = ctypes.c_char_p
    print("openblas core:", lib.openblas_get_corename().decode())
    print("openblas config:", lib.openblas_get_config().decode())
except AttributeError:
    print("openblas core: not OpenBLAS (reference or another BLAS)")
EOF
fi
echo "=="
