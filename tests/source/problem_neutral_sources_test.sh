#!/usr/bin/env bash
# The library is problem-neutral: no file under src/ names a particular problem or the paper's
# figures and numbers (issue 11). Problem facts live under problems/, paper-specific text under
# problems/iibm_axis1 (e.g. paper_reproduction_note.md) or configs/.
#
# Usage: problem_neutral_sources_test.sh SOURCE_DIR
# Fails (exit 1) listing every offending line. No line may opt out.
set -u
src="${1:?usage: $0 SOURCE_DIR}/src"
[ -d "$src" ] || { echo "no such directory: $src" >&2; exit 2; }

# pattern, grep flags (-i where case does not matter)
patterns=(
  'iibm|-i'                   # the shipped problem's name, any case
  'carriage_|-i'              # its signal and parameter names
  'Table 2([^.0-9]|$)|-i'     # the paper's Table 2 (not "Table 2.3" of a numerical text)
  '\bFigs?\. ?[0-9]|'         # the paper's figures, "Fig. 10", "Figs. 8"
  '0\.5588|'                  # the IIBM travel
  '36 rad/s|-i'               # the IIBM disturbance frequency
  '20,?000 counts|-i'         # the IIBM encoder scale
  '25\.133|9\.1095|'           # the paper's eq. (1) design model (tests/testing/paper_design.h)
  'MakePaper|'                # helpers that build the paper's example (they belong in tests)
  '3\.175|1/8 in|-i'           # the IIBM settling band (a spec value, problems/*/spec.yaml)
  '\b36\.0\b|'                 # the IIBM disturbance frequency as a default value
)
status=0
for entry in "${patterns[@]}"; do
  pattern="${entry%|*}"
  flags="${entry##*|}"
  hits=$(grep -rnE $flags -e "$pattern" "$src" || true)
  if [ -n "$hits" ]; then
    echo "src/ names a problem or the paper (pattern '$pattern'):"
    echo "$hits"
    status=1
  fi
done
[ $status -eq 0 ] && echo "src/ is problem-neutral (${#patterns[@]} patterns)"
exit $status
