# Shared by the test scripts that check a tool's tables: source it, then
#   csvHasNonFinite CSV   true when a data row of CSV holds nan or inf where the table may not
# Where a value is missing on purpose: packBed's phases.csv gives a creep speed (column 7) only for a
# phase the creep criterion measured, and an empty profile bin or an unsampled core (profile.csv,
# summary.csv, gradation.csv) is written as nan.
csvHasNonFinite() {
  local csv="$1" skip=0
  case "$csv" in
    */phases.csv) skip=7 ;;
    */profile.csv | */summary.csv | */gradation.csv) return 1 ;;
  esac
  ! awk -F, -v skip="$skip" 'NR > 1 { for (i = 1; i <= NF; i++) if (i != skip && tolower($i) ~ /^-?(nan|inf)$/) bad = 1 }
      END { exit bad }' "$csv"
}
