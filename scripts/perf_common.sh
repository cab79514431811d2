# Sourced by scripts/profile_update.sh and scripts/profile_run.sh: what both print around a perf
# record. cpu_line: the CPU family and AVX-512 flags that every benchmark figure names;
# perf_shares DATA: the shares by library and the top symbols of a perf.data file (oneDNN's JIT
# kernels show as [JIT], a library of their own, and are left out of the symbols).
cpu_flag() { grep -m1 '^flags' /proc/cpuinfo | grep -qw "$1" && echo 1 || echo 0; }
cpu_line() {
  echo "cpu_family=$(awk '/^cpu family/{print $4; exit}' /proc/cpuinfo) avx512f=$(cpu_flag avx512f) avx512_bf16=$(cpu_flag avx512_bf16)"
}
perf_shares() {
  echo "# shares by library"
  perf report -i "$1" --no-children --sort dso 2> /dev/null | grep -E '^ +[0-9.]+%' | head -"${2:-6}"
  echo "# top symbols"
  perf report -i "$1" --no-children --sort dso,symbol 2> /dev/null | grep -E '^ +[0-9.]+%' | grep -v '\[JIT\]' |
    head -"${3:-12}" | cut -c1-150
}
