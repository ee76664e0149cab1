#!/usr/bin/env bash
# Every citation in the repository must resolve inside the repository.
#
# 1. No file (node_modules, .git and build folders excepted) may point at documents that users of
#    the repository do not have: the shared design notes and specs kept beside the repository,
#    their section and decision numbers, or informal "spec §N" citations. Project documents are
#    cited as `docs/FILE.md §N` (a numbered section) and `docs/decisions.md D5` (or `B7`).
# 2. Every `docs/FILE.md §N[.M]` citation names an existing file with a heading that starts with
#    N ("## N. Title", "### N.M Title"; "§N" also counts), and every `docs/decisions.md D5` or
#    `B7` citation a heading of docs/decisions.md that starts with that id.
# Prints FILE:LINE: what is wrong, for each problem; exits 1 if there is any.
#   check_doc_references.sh SOURCE_DIR
set -uo pipefail
root="${1:?usage: check_doc_references.sh SOURCE_DIR}"
cd "$root" || { echo "check_doc_references.sh: no such folder: $root"; exit 1; }

self="check_doc_references.sh"   # this file spells out the patterns, so it is not scanned
grep_tree() {  # grep_tree GREP-OPTIONS... : every text file of the tree, as FILE:LINE:TEXT
  grep -rnIE --exclude-dir=node_modules --exclude-dir=.git --exclude-dir=build --exclude-dir='build-*' \
    --exclude="$self" "$@" . 2>/dev/null | sed 's|^\./||'
}

problems=0
report() { echo "$1: $2"; problems=$((problems + 1)); }
split_hit() {  # split_hit FILE:LINE:TEXT → where=FILE:LINE, text=TEXT
  local rest="${1#*:}"
  where="${1%%:*}:${rest%%:*}"
  text="${rest#*:}"
  text="${text#"${text%%[![:space:]]*}"}"
}

# --- 1. citations of documents outside the repository -----------------------------------------
# The patterns are assembled from pieces so that this file does not itself contain the
# citations it looks for.
up='\.\.'; folder='sha''red'; design='DES''IGN'; style='STY''LE'; specs='spe''cs'
outside=(
  -e "${up}/${folder}"                                  # the folder beside the repository
  -e "\\b${folder}/(${design}|${style}|${specs}|paper)"   # ... under any path
  -e "\\b${design}( ?§|\\.md|:|'s )"                    # the design notes, by section or name
  -e "\\b${specs}/[A-Za-z0-9_.-]+\\.md"                  # a spec file by name
  -e "\\b${style}\\.md"
  -e '\b[Ss]pecs? ?(§|B[0-9]|pitfall)'                 # informal spec citations
)
while IFS= read -r hit; do
  [ -n "$hit" ] || continue
  split_hit "$hit"
  report "$where" "cites a document outside the repository: $text"
done < <(grep_tree "${outside[@]}")
# A decision is cited as docs/decisions.md D5, never as "decision D5" alone.
while IFS= read -r hit; do
  [ -n "$hit" ] || continue
  split_hit "$hit"
  [[ "$text" == *docs/decisions.md* ]] && continue
  report "$where" "a decision cited without docs/decisions.md: $text"
done < <(grep_tree -e '\b[Dd]ecisions? D[0-9]')

# --- 2. section citations must resolve -------------------------------------------------------
declare -A headings   # FILE → its heading lines, read once
has_heading() {  # has_heading FILE ID: a Markdown heading that starts with ID or §ID
  local file="$1" id="$2" h
  if [ -z "${headings[$file]+set}" ]; then
    headings[$file]=$(grep -E '^#{1,6} ' "$file")
  fi
  while IFS= read -r h; do
    h="${h#"${h%%[!#]*}"}"   # drop the #s
    h="${h# }"
    h="${h#§}"
    [[ "$h" == "$id" || "$h" == "$id "* || "$h" == "$id." || "$h" == "$id. "* ]] && return 0
  done <<<"${headings[$file]}"
  return 1
}
checked=0
section_re='§([0-9]+(\.[0-9]+)*)'
# FILE.md §N, optionally followed by ", §M" or " and §M"
while IFS= read -r hit; do
  [ -n "$hit" ] || continue
  split_hit "$hit"
  cite="$text"
  doc="${cite%% *}"
  if [[ "$doc" != docs/* ]]; then
    report "$where" "'$cite': cite sections of project documents by their path under docs/"
    continue
  fi
  if [ ! -f "$doc" ]; then
    report "$where" "'$cite': $doc does not exist"
    continue
  fi
  rest="$cite"
  while [[ "$rest" =~ $section_re ]]; do
    sec="${BASH_REMATCH[1]}"
    rest="${rest#*"${BASH_REMATCH[0]}"}"
    checked=$((checked + 1))
    has_heading "$doc" "$sec" || report "$where" "'$cite': $doc has no heading that starts with $sec"
  done
done < <(grep_tree -o -e '[A-Za-z0-9_./-]+\.md §[0-9]+(\.[0-9]+)*((,| and|, and) §[0-9]+(\.[0-9]+)*)*')
# docs/decisions.md D5 or B7, optionally followed by ", D6", "/D3", " and D9" (or ", 9": same letter)
id_re='([DB]?)([0-9]+)'
while IFS= read -r hit; do
  [ -n "$hit" ] || continue
  split_hit "$hit"
  cite="$text"
  if [ ! -f docs/decisions.md ]; then
    report "$where" "'$cite': docs/decisions.md does not exist"
    continue
  fi
  rest="${cite#docs/decisions.md }"
  kind=""
  while [[ "$rest" =~ $id_re ]]; do
    [ -n "${BASH_REMATCH[1]}" ] && kind="${BASH_REMATCH[1]}"
    id="$kind${BASH_REMATCH[2]}"
    rest="${rest#*"${BASH_REMATCH[0]}"}"
    checked=$((checked + 1))
    has_heading docs/decisions.md "$id" || report "$where" "'$cite': docs/decisions.md has no heading that starts with $id"
  done
done < <(grep_tree -o -e 'docs/decisions\.md [DB][0-9]+((, |/| and )[DB]?[0-9]+)*')

echo "$checked section citations checked; $problems problem(s)"
[ "$problems" -eq 0 ]
