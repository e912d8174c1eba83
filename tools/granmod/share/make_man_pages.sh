#!/usr/bin/env bash
# Man pages from the tool's own --help (help2man): granmod.1 and granmod-COMMAND.1 for each
# command `granmod --help` lists, into FOLDER.
#   make_man_pages.sh GRANMOD VERSION FOLDER
set -euo pipefail
granmod=$1 version=$2 folder=$3
mkdir -p "$folder"
page() {  # page NAME COMMAND-LINE DESCRIPTION
  help2man --no-info --section=1 --source="granmod $version" --manual="granmod manual" \
    --version-string="$version" --name="$3" "$2" | sed "s/^\.TH GRANMOD /.TH $(tr a-z A-Z <<<"$1") /" >"$folder/$1.1"
}
page granmod "$granmod" "elasticity of granular sphere packings: theory, force fits, DEM packings and probes"
# "  NAME   Description...": the commands and the first clause of each description.
"$granmod" --help | sed -n '/^Subcommands:/,$ s/^  \([a-z][a-z-]*\)  *\(.*\)/\1\t\2/p' |
  while IFS=$'\t' read -r command description; do
    summary=$(sed -E 's/[.:(;`].*//; s/ +$//; s/^(.)/\l\1/' <<<"$description" | cut -c1-90)
    page "granmod-$command" "$granmod $command" "$summary"
  done
