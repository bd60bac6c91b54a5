#!/usr/bin/env bash
# The demo's report.html in headless Chromium:
#   page_test.sh OMNIGUIDE SOURCE_DIR OUT_DIR
# Runs `omniguide demo` on straight_short, opens OUT_DIR/demo/report.html with no network,
# and checks that the page rendered (its load handler ran), that every figure decoded, that
# no console message was logged (the page logs none of its own: any is an error), and that
# every summary field is explained; saves OUT_DIR/report.png (docs/images/report.png is one).
set -euo pipefail
omniguide=$1 src=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
fail() { echo "page_test: FAIL: $*" >&2; exit 1; }
chromium_bin=$(command -v chromium || true)
[[ -n "$chromium_bin" ]] || fail "chromium is not installed (scripts/install-deps.sh installs it)"

"$omniguide" demo --world "$src/config/worlds/straight_short.yaml" --out "$out/demo" \
  > "$out/demo.log" 2>&1 || { cat "$out/demo.log" >&2; fail "omniguide demo failed"; }
report="$out/demo/report.html"
[[ -s "$report" ]] || fail "no $report"
# Self-contained: nothing is fetched from anywhere (data: URIs and inline style and script).
if grep -Eo '(src|href)="[^"#][^"]*"' "$report" | grep -v '^src="data:' | grep -q .; then
  fail "report.html refers to outside files: $(grep -Eo '(src|href)="[^"#][^"]*"' "$report" |
    grep -v '^src="data:' | head -3 | tr '\n' ' ')"
fi
grep -q 'unexplained' "$report" && fail "summary fields without a meaning: $(grep -o \
  '<code>[a-z_0-9]*</code></td><td class="value">[^<]*</td><td class="meaning unexplained"' \
  "$report" | sed 's/<[^>]*>/ /g' | awk '{print $1}' | tr '\n' ' ')"
figures=$(find "$out/demo/teach" "$out/demo/guide" -name '*.png' | wc -l)

# Chromium's own flags for a machine with no display, GPU, D-Bus or network (env notes).
flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run
       --disable-background-networking --disable-component-update --disable-sync
       --hide-scrollbars --virtual-time-budget=10000)
"$chromium_bin" "${flags[@]}" --user-data-dir="$out/profile-dom" --enable-logging=stderr --v=0 \
  --dump-dom "file://$report" > "$out/dom.html" 2> "$out/chromium.log" ||
  fail "chromium failed: $(tail -3 "$out/chromium.log")"
body=$(grep -o '<body[^>]*>' "$out/dom.html" | head -1)
echo "page_test: $body"
[[ "$body" == *'data-rendered="yes"'* ]] || fail "the page's load handler did not run"
[[ "$body" == *"data-figures=\"$figures\""* ]] || fail "expected $figures figures on the page"
[[ "$body" == *'data-figures-broken="0"'* ]] || fail "figures did not load: $body"
if grep -q ':CONSOLE' "$out/chromium.log"; then
  fail "console messages: $(grep ':CONSOLE' "$out/chromium.log" | head -3)"
fi

"$chromium_bin" "${flags[@]}" --user-data-dir="$out/profile-shot" --window-size=1280,1600 \
  --screenshot="$out/report.png" "file://$report" > /dev/null 2>> "$out/chromium.log" ||
  fail "the screenshot failed"
[[ -s "$out/report.png" ]] || fail "no screenshot"
echo "page_test: ok: $figures figures, no console messages; screenshot $out/report.png"
