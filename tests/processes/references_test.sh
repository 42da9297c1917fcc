#!/usr/bin/env bash
# Every reference resolves inside the repository: relative links in the
# Markdown files, paths named in code comments and docs (docs/tests.md,
# io/robot/align.hpp, config/scenes/assembly.json, ...), and the sections
# they name ("docs/memory_and_hubs.md, The sheet" needs a heading "The
# sheet" there).
#   references_test.sh [REPO_DIR]
set -uo pipefail
cd "${1:-$(dirname "$0")/../..}"
failed=0
bad() { echo "FAIL $*"; failed=$((failed + 1)); }
checked=0

# 1. Markdown links [text](target): relative to the file, #anchor dropped.
while IFS= read -r md; do
  dir=$(dirname "$md")
  while IFS= read -r target; do
    target=${target%%#*}
    [ -z "$target" ] && continue
    case "$target" in http://* | https://* | mailto:*) continue ;; esac
    checked=$((checked + 1))
    [ -e "$dir/$target" ] || bad "$md links to '$target', which is not there"
  done < <(grep -oE '\]\([^) ]+\)' "$md" | sed -E 's/^\]\((.*)\)$/\1/')
done < <(git ls-files '*.md')

# 2. Paths named anywhere in sources, scripts, configuration and docs.
top='(docs|config|tests|io|neural|actors|messages|examples|cmake)'
while IFS=: read -r file ref; do
  ref=${ref%.}
  # placeholders (config/robots/NAME/robot.json, examples/NN_name.sh)
  [[ $ref =~ /[A-Z][A-Z]+[/_.] ]] && continue
  checked=$((checked + 1))
  # from the repository's top, or from the naming file's folder (includes,
  # CMake sources)
  [ -e "$ref" ] || [ -e "$(dirname "$file")/$ref" ] || [ -e "tests/$ref" ] ||
    bad "$file names '$ref', which is not in the repository"
done < <(git ls-files '*.cpp' '*.hpp' '*.sh' '*.json' '*.ini' '*.md' '*.txt' '*.cmake' '*.in' |
  xargs grep -oE "(^|[^A-Za-z0-9_./-])$top/[A-Za-z0-9_./-]+\.(md|hpp|cpp|json|ini|sh|txt|cmake|urdf|png)(\.in)?" |
  sed -E "s/:[^A-Za-z0-9_.\/-]?/:/" | sort -u)

# 3. Sections: "FILE.md, Heading words" needs a heading starting so there.
while IFS= read -r hit; do
  file=${hit%%.md, *}.md
  section=${hit#*.md, }
  checked=$((checked + 1))
  if [ ! -f "$file" ]; then
    bad "section reference '$hit': no file $file"
  elif ! grep -qE "^#+ $section" "$file"; then
    bad "'$hit': $file has no heading '$section'"
  fi
done < <(git ls-files '*.cpp' '*.hpp' '*.sh' '*.json' '*.ini' '*.md' '*.txt' |
  xargs grep -ohE "(docs/[a-z_]+|README)\.md, (The [a-z]+|[A-Z][a-z]+)" | sort -u)

echo "references: $checked checked, $failed unresolved"
[ $failed -eq 0 ]
