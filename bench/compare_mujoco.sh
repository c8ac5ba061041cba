#!/bin/sh
# crawlsim against the MuJoCo anchor (issue 14), the 10 s crawl, at equal accuracy and at
# equal step. Equal accuracy: each engine at its largest step whose 10 s travel is within
# 1 % of its own 0.2 ms run: crawlsim in its DEFAULT configuration (the scenario's default
# step and PhysicsOptions' default integrator (on main implicit-contact at 3 ms; OURS_INTEGRATOR=
# semi-explicit-euler OURS_STEP=0.002 for the old default); no option
# passed), MuJoCo at MJ_STEP with its Euler/Newton defaults. Equal step: both at
# EQUAL_STEP (crawlsim's default integrator). The script first measures that accuracy (each
# engine at 0.2 ms and at its step, printed), then ROUNDS interleaved rounds: ours, MuJoCo
# at equal accuracy, ours, MuJoCo at equal step, every run pinned to the same core
# (taskset: the cores of a shared VM differ in speed by up to 1.5x from one minute to the
# next). crawlsim runs through crawlsim_bench (the `crawlsim run` code path: scenario,
# Runner, trajectory.csv and events.csv logging on), RTF = simulated / wall time of the run
# loop, as the anchor's rtf. Prints every run, each round's ratios, the medians.
# Not a test (wall-clock).
#   bench/compare_mujoco.sh [ROUNDS]     (from the repository root, after a build and after
#                                         the anchor's ./build.sh)
# ANCHOR (default ../shared/anchors/engines), BENCH (default build/bench/crawlsim_bench),
# SCENARIO (default scenarios/crawl.lua), CORE (default 0; "none" = no pinning),
# OURS_INTEGRATOR, OURS_STEP (default empty: crawlsim's defaults), MJ_STEP (default 0.003),
# EQUAL_STEP (default 0.002), FINE_STEP (default 0.0002), EQUAL_INTEGRATOR (crawlsim's
# integrator at the equal step, default OURS_INTEGRATOR) override. DURATION (default 10):
# the simulated seconds of each timed run (the accuracy runs stay 10 s); a 10 s run takes
# 40-150 ms of wall time, which a shared machine's noise swamps.
set -eu
ROUNDS=${1:-5}
ANCHOR=${ANCHOR:-$(cd "$(dirname "$0")/../.." && pwd)/shared/anchors/engines}
BENCH=${BENCH:-build/bench/crawlsim_bench}
SCENARIO=${SCENARIO:-scenarios/crawl.lua}
CORE=${CORE:-0}
OURS_INTEGRATOR=${OURS_INTEGRATOR:-}
OURS_STEP=${OURS_STEP:-}
MJ_STEP=${MJ_STEP:-0.003}
EQUAL_STEP=${EQUAL_STEP:-0.002}
EQUAL_INTEGRATOR=${EQUAL_INTEGRATOR:-$OURS_INTEGRATOR}
FINE_STEP=${FINE_STEP:-0.0002}
DURATION=${DURATION:-10}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
[ -x "$ANCHOR/bin/mj_crawl" ] || { echo "no $ANCHOR/bin/mj_crawl: run $ANCHOR/build.sh" >&2; exit 2; }
[ -x "$BENCH" ] || { echo "no $BENCH: build crawlsim first" >&2; exit 2; }
pin=""
if [ "$CORE" != none ] && command -v taskset > /dev/null 2>&1; then pin="taskset -c $CORE"; fi

# field NAME of a RESULT line on stdin
field() { sed -n "s/^RESULT.* $1=\([^ ]*\).*/\1/p"; }
# ours INTEGRATOR STEP [SECONDS] -> RESULT line (an empty argument: crawlsim's default)
ours() {
  set -- ${1:+--integrator "$1"} ${2:+--step "$2"} --duration "${3:-10}"
  $pin "$BENCH" "$SCENARIO" --repeat 1 --no-overhead --no-accuracy "$@" --out "$TMP/ours" | grep '^RESULT'
}
# mj STEP [SECONDS] -> RESULT line
mj() { (cd "$ANCHOR" && $pin bin/mj_crawl model/crawler.xml --dt "$1" --time "${2:-10}" --repeat 1) | grep '^RESULT'; }
pct() { awk -v a="$1" -v b="$2" 'BEGIN { d = (a - b) / b; if (d < 0) d = -d; printf "%.2f", 100 * d }'; }
div() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a / b }'; }
med() { sort -g "$1" | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

echo "uptime at start: $(uptime)"
echo "timed runs: $DURATION s simulated each"
# Accuracy: travel at the step against the 0.2 ms run of the same engine (and integrator);
# for crawlsim also where the hands land (crawlsim_bench's accuracy run: each touchdown of
# the fine run against the same hand's nearest in time) and the final heading.
set -- ${OURS_INTEGRATOR:+--integrator "$OURS_INTEGRATOR"} ${OURS_STEP:+--step "$OURS_STEP"}
line=$($pin "$BENCH" "$SCENARIO" --repeat 1 --no-overhead --fine-step "$FINE_STEP" "$@" --out "$TMP/ours" | grep '^RESULT')
oa=$(echo "$line" | field dx); ostep=$(echo "$line" | field dt); ointeg=$(echo "$line" | field integrator)
of=$(echo "$line" | field dx_fine)
landings="landings max $(echo "$line" | field landing_max_m) m, mean $(echo "$line" | field landing_mean_m) m off the fine run's ($(echo "$line" | field landings_unmatched) unmatched), final heading $(echo "$line" | field heading_diff_deg) deg off"
how="its default configuration"; [ -z "$OURS_INTEGRATOR$OURS_STEP" ] || how="given"
echo "scenario $SCENARIO; pinned: ${pin:-no}; crawlsim $ointeg at $ostep s ($how)," \
     "MuJoCo at $MJ_STEP s; equal step $EQUAL_STEP s (crawlsim ${EQUAL_INTEGRATOR:-$ointeg})"
mf=$(mj "$FINE_STEP" | field dx); ma=$(mj "$MJ_STEP" | field dx)
echo "accuracy: crawlsim travel $oa m at $ostep s vs $of m at $FINE_STEP s: $(pct "$oa" "$of") %;" \
     "MuJoCo $ma m at $MJ_STEP s vs $mf m at $FINE_STEP s: $(pct "$ma" "$mf") % (both must be <= 1 %)"
echo "crawlsim $landings"

i=1
while [ "$i" -le "$ROUNDS" ]; do
  oA=$(ours "$OURS_INTEGRATOR" "$OURS_STEP" "$DURATION" | field rtf)
  mA=$(mj "$MJ_STEP" "$DURATION" | field rtf)
  oS=$(ours "$EQUAL_INTEGRATOR" "$EQUAL_STEP" "$DURATION" | field rtf)
  mS=$(mj "$EQUAL_STEP" "$DURATION" | field rtf)
  rA=$(div "$oA" "$mA"); rS=$(div "$oS" "$mS")
  printf 'round %d: equal accuracy ours rtf=%.2f mujoco rtf=%.2f ratio=%s | equal step ours rtf=%.2f mujoco rtf=%.2f ratio=%s\n' \
    "$i" "$oA" "$mA" "$rA" "$oS" "$mS" "$rS"
  echo "$oA" >> "$TMP/oA"; echo "$mA" >> "$TMP/mA"; echo "$rA" >> "$TMP/rA"
  echo "$oS" >> "$TMP/oS"; echo "$mS" >> "$TMP/mS"; echo "$rS" >> "$TMP/rS"
  i=$((i + 1))
done
echo "uptime at end: $(uptime)"
echo "median of $ROUNDS, equal accuracy: ours rtf=$(med "$TMP/oA") mujoco rtf=$(med "$TMP/mA")" \
     "ratio of medians=$(div "$(med "$TMP/oA")" "$(med "$TMP/mA")") median of round ratios=$(med "$TMP/rA")" \
     "(min $(sort -g "$TMP/rA" | head -n1), max $(sort -g "$TMP/rA" | tail -n1))"
echo "median of $ROUNDS, equal step $EQUAL_STEP s: ours rtf=$(med "$TMP/oS") mujoco rtf=$(med "$TMP/mS")" \
     "ratio of medians=$(div "$(med "$TMP/oS")" "$(med "$TMP/mS")") median of round ratios=$(med "$TMP/rS")" \
     "(min $(sort -g "$TMP/rS" | head -n1), max $(sort -g "$TMP/rS" | tail -n1))"
