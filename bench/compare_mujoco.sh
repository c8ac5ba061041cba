#!/bin/sh
# Interleaved speed comparison for issue 6: `crawlsim run scenarios/crawl.lua` (10 s crawl,
# default settings, logging on; RTF from its summary.json) against the MuJoCo anchor
# (bin/mj_crawl model/crawler.xml --dt 0.001 --time 10 --repeat 1), ours, MuJoCo, ours, ...
# Both runs of a round are pinned to the same core (taskset): the cores of a shared VM
# differ in speed by up to 1.5x from one minute to the next, which would otherwise decide
# the ratio. Prints every run, each round's ratio, and the medians. Not a test (wall-clock).
#   bench/compare_mujoco.sh [ROUNDS] [-- EXTRA crawlsim run ARGS]
#                                      (from the repository root, after a build and after
#                                       the anchor's ./build.sh)
# ANCHOR (default ../shared/anchors/engines), CRAWLSIM (default build/crawlsim),
# SCENARIO (default scenarios/crawl.lua), CORE (default 0; "none" = no pinning) override.
set -eu
ROUNDS=${1:-5}
[ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
ANCHOR=${ANCHOR:-$(cd "$(dirname "$0")/../.." && pwd)/shared/anchors/engines}
CRAWLSIM=${CRAWLSIM:-build/crawlsim}
SCENARIO=${SCENARIO:-scenarios/crawl.lua}
CORE=${CORE:-0}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
[ -x "$ANCHOR/bin/mj_crawl" ] || { echo "no $ANCHOR/bin/mj_crawl: run $ANCHOR/build.sh" >&2; exit 2; }
pin=""
if [ "$CORE" != none ] && command -v taskset > /dev/null 2>&1; then pin="taskset -c $CORE"; fi
echo "crawlsim: $($CRAWLSIM --version); scenario $SCENARIO $*; pinned: ${pin:-no}"
echo "uptime at start: $(uptime)"
i=1
while [ "$i" -le "$ROUNDS" ]; do
  $pin "$CRAWLSIM" run "$SCENARIO" --quiet --out "$TMP/ours$i" "$@" > /dev/null
  ours=$(sed -n 's/.*"real_time_factor": *\([0-9.eE+-]*\).*/\1/p' "$TMP/ours$i/summary.json")
  mj=$(cd "$ANCHOR" && $pin bin/mj_crawl model/crawler.xml --dt 0.001 --time 10 --repeat 1 | sed -n 's/^RESULT.* rtf=\([0-9.eE+-]*\).*/\1/p')
  ratio=$(awk -v a="$ours" -v b="$mj" 'BEGIN { printf "%.3f", a / b }')
  printf 'round %d: ours rtf=%.2f mujoco rtf=%.2f ratio=%s\n' "$i" "$ours" "$mj" "$ratio"
  echo "$ours" >> "$TMP/ours.txt"
  echo "$mj" >> "$TMP/mj.txt"
  echo "$ratio" >> "$TMP/ratio.txt"
  i=$((i + 1))
done
echo "uptime at end: $(uptime)"
med() { sort -g "$1" | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
mo=$(med "$TMP/ours.txt")
mm=$(med "$TMP/mj.txt")
echo "median of $ROUNDS: ours rtf=$mo mujoco rtf=$mm ratio of medians=$(awk -v a="$mo" -v b="$mm" 'BEGIN { printf "%.3f", a / b }') median of round ratios=$(med "$TMP/ratio.txt") (min $(sort -g "$TMP/ratio.txt" | head -n1), max $(sort -g "$TMP/ratio.txt" | tail -n1))"
