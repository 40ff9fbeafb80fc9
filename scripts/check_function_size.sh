#!/usr/bin/env bash
# Fails when a function in src/ or apps/ is longer than 80 lines (clang-tidy's readability-function-size,
# counting whitespace and comments), unless scripts/function_size_allowlist.txt names it.
#
#   scripts/check_function_size.sh [build-dir]     (default: build; needs its compile_commands.json)
#
# Checks the translation units of src/ and apps/ that the build directory compiles, and the headers of
# src/ they include. SHARC_TIDY_JOBS (default 2) clang-tidy processes run at once.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
allowlist="$root/scripts/function_size_allowlist.txt"
threshold=80
tidy="${CLANG_TIDY:-clang-tidy-14}"

command -v "$tidy" >/dev/null || { echo "check_function_size: $tidy not found (scripts/setup.sh installs it)" >&2; exit 2; }
[ -f "$build/compile_commands.json" ] || { echo "check_function_size: no $build/compile_commands.json (configure first)" >&2; exit 2; }

mapfile -t files < <(/usr/bin/python3 - "$build/compile_commands.json" "$root" <<'EOF'
import json, sys
entries, root = json.load(open(sys.argv[1])), sys.argv[2]
for f in sorted({e["file"] for e in entries}):
    if f.startswith(root + "/src/") or f.startswith(root + "/apps/"):
        print(f)
EOF
)
[ ${#files[@]} -gt 0 ] || { echo "check_function_size: no file of src/ or apps/ in $build/compile_commands.json" >&2; exit 2; }

# The build passes GCC's warning flags; clang would reject the ones it does not know.
config="{Checks: '-*,readability-function-size', CheckOptions: [{key: readability-function-size.LineThreshold, value: $threshold}]}"
out="$(mktemp)"
err="$(mktemp)"
trap 'rm -f "$out" "$err"' EXIT
printf '%s\0' "${files[@]}" |
  xargs -0 -n 1 -P "${SHARC_TIDY_JOBS:-2}" "$tidy" -p "$build" --quiet --config="$config" \
    --header-filter="^$root/(src|apps)/" --extra-arg=-Wno-unknown-warning-option >"$out" 2>"$err" || true
# A file clang cannot parse may not be fully measured: that fails, unless the allow-list names the file
# with "(clang-errors)" and why (code GCC accepts and clang 14 does not; its functions are still found).
tolerated="$(sed -e 's/#.*//' "$allowlist" | awk '$2 == "(clang-errors)" {print $1}')"
failed_files="$(sed -n 's|^Error while processing \(.*\)\.$|\1|p' "$err" | sed "s|^$root/||" | sort -u)"
untolerated=""
while read -r f; do
  [ -n "$f" ] || continue
  if grep -qxF "$f" <<<"$tolerated"; then echo "clang errors tolerated: $f"; else untolerated+="$f "; fi
done <<<"$failed_files"
if [ -n "$untolerated" ]; then
  echo "check_function_size: clang-tidy could not process: $untolerated" >&2
  grep "error:" "$out" | sort -u | head -20 >&2
  exit 2
fi

# One line per long function: "<path relative to the root> <function> <lines>".
found="$(awk -v root="$root/" '
  /warning: function .* exceeds recommended size\/complexity thresholds \[readability-function-size\]/ {
    split($0, loc, ":"); file = loc[1]; sub(root, "", file)
    name = $0; sub(/.*warning: function \047/, "", name); sub(/\047 exceeds.*/, "", name)
    pending = 1; next
  }
  pending && /note: [0-9]+ lines including whitespace and comments/ {
    n = $0; sub(/.*note: /, "", n); sub(/ lines.*/, "", n)
    print file, name, n; pending = 0
  }' "$out" | sort -u)"

# The allow-list: "<path> <function>  # why", one per line.
allowed="$(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' "$allowlist" | awk '$2 != "(clang-errors)" {print $1, $2}' | sort -u)"
status=0
while read -r file name n; do
  [ -n "$file" ] || continue
  if grep -qxF "$file $name" <<<"$allowed"; then
    echo "allowed: $file $name ($n lines)"
  else
    echo "too long: $file $name ($n lines, at most $threshold)"; status=1
  fi
done <<<"$found"
# An entry that no longer matches a long function is stale: the list only shrinks.
while read -r file name; do
  [ -n "$file" ] || continue
  printf '%s\n' "${files[@]}" | grep -qxF "$root/$file" || continue   # not compiled in this build
  grep -q "^$file $name " <<<"$found" || { echo "stale allow-list entry: $file $name (not over $threshold lines)"; status=1; }
done <<<"$allowed"
while read -r f; do
  [ -n "$f" ] || continue
  printf '%s\n' "${files[@]}" | grep -qxF "$root/$f" || continue
  grep -qxF "$f" <<<"$failed_files" || { echo "stale allow-list entry: $f (clang-errors), clang processes it"; status=1; }
done <<<"$tolerated"
[ $status -eq 0 ] && echo "check_function_size: ${#files[@]} files, every function at most $threshold lines or allowed"
exit $status
