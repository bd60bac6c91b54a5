#!/usr/bin/env bash
# One harness's test (CMakeLists.txt, omniguide_add_fuzzer):
#   run.sh HARNESS LIBFUZZER SECONDS WORKDIR SEED_DIR... REGRESSION_DIR
# LIBFUZZER true (Clang + sanitizers): fuzz for SECONDS from the seeds and regression inputs
# (all read-only; what libFuzzer finds goes to WORKDIR/corpus, a crash to WORKDIR/crash-*).
# Otherwise: run every seed and regression input once through the harness.
# A longer campaign: fuzz/campaign.sh.
set -euo pipefail
harness=$1 libfuzzer=$2 seconds=$3 workdir=$4
shift 4
rm -rf "$workdir"
mkdir -p "$workdir/corpus"
if [[ "$libfuzzer" == "1" || "$libfuzzer" == "ON" || "$libfuzzer" == "true" ]]; then
  # -rss_limit_mb: the sanitizers and a 1600x1200 camera need more than the 2 GB default on a
  # bad day; a real leak or blow-up still fails. -timeout: one input may take 10 s (a world
  # rendered under ASan), never more.
  exec "$harness" -max_total_time="$seconds" -rss_limit_mb=4096 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$workdir/" "$workdir/corpus" "$@"
fi
exec "$harness" "$@"
