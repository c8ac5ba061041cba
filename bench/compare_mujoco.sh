#!/bin/sh
# Interleaved speed comparison for issue 6: `crawlsim run scenarios/crawl.lua` (10 s crawl,
# default settings, logging on; RTF from its summary.json) against the MuJoCo anchor
# (bin/mj_crawl model/crawler.xml --dt 0.001 --time 10 --repeat 1), ours, MuJoCo, ours, ...
# Prints every run and the medians. Not a test (wall-clock).
#   bench/compare_mujoco.sh [ROUNDS]   (from the repository root, after a build and after
#                                       the anchor's ./build.sh)
# ANCHOR (default ../shared/anchors/engines), CRAWLSIM (default build/crawlsim) override.
set -eu
ROUNDS=${1:-5}
ANCHOR=${ANCHOR:-$(cd "$(dirname "$0")/../.." && pwd)/shared/anchors/engines}
CRAWLSIM=${CRAWLSIM:-build/crawlsim}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
[ -x "$ANCHOR/bin/mj_crawl" ] || { echo "no $ANCHOR/bin/mj_crawl: run $ANCHOR/build.sh" >&2; exit 2; }
echo "uptime at start: $(uptime)"
i=1
while [ "$i" -le "$ROUNDS" ]; do
  "$CRAWLSIM" run scenarios/crawl.lua --quiet --out "$TMP/ours$i" > /dev/null
  ours=$(sed -n 's/.*"real_time_factor": *\([0-9.eE+-]*\).*/\1/p' "$TMP/ours$i/summary.json")
  mj=$(cd "$ANCHOR" && bin/mj_crawl model/crawler.xml --dt 0.001 --time 10 --repeat 1 | sed -n 's/^RESULT.* rtf=\([0-9.eE+-]*\).*/\1/p')
  echo "round $i: ours rtf=$ours mujoco rtf=$mj"
  echo "$ours" >> "$TMP/ours.txt"
  echo "$mj" >> "$TMP/mj.txt"
  i=$((i + 1))
done
echo "uptime at end: $(uptime)"
med() { sort -g "$1" | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
mo=$(med "$TMP/ours.txt")
mm=$(med "$TMP/mj.txt")
echo "median of $ROUNDS: ours rtf=$mo mujoco rtf=$mm ratio ours/mujoco=$(awk -v a="$mo" -v b="$mm" 'BEGIN { printf "%.3f", a / b }')"
