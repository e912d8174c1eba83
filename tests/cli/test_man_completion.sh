#!/usr/bin/env bash
# The man pages (one per command `granmod --help` lists, each rendering its options) and the
# bash completion (commands, options, an option's choices, files), as installed.
#   test_man_completion.sh GRANMOD MAN_FOLDER COMPLETION_SCRIPT
set -u
granmod=$1 man_folder=$2 completion=$3
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

commands=$("$granmod" --help | sed -n '/^Subcommands:/,$ s/^  \([a-z][a-z-]*\) .*/\1/p')
[ "$(wc -w <<<"$commands")" -ge 13 ] || fail "granmod --help lists $(wc -w <<<"$commands") commands"
[ -f "$man_folder/granmod.1" ] || fail "no granmod.1"
for command in $commands; do
  page=$man_folder/granmod-$command.1
  [ -f "$page" ] || { fail "no man page for $command"; continue; }
  grep -q "^\.TH GRANMOD-$(tr a-z A-Z <<<"$command") " "$page" || fail "$page: its title"
  # Every option of the command's --help is in its page.
  for option in $("$granmod" "$command" --help | grep -oE -- '^ +--[a-z][a-z0-9-]*' | tr -d ' '); do
    grep -q -- "$(sed 's/-/\\\\-/g' <<<"$option")" "$page" || fail "$page: no $option"
  done
done
if command -v man >/dev/null; then
  MANWIDTH=80 man -l "$man_folder/granmod-pack.1" 2>/dev/null | grep -q "granmod pack - make" || fail "man -l granmod-pack.1"
fi

source "$completion"
complete_words() {  # complete_words WORD...: what the completion offers for the last word
  COMP_WORDS=("$@"); COMP_CWORD=$((${#COMP_WORDS[@]} - 1)); COMPREPLY=(); _granmod; echo "${COMPREPLY[*]}"
}
PATH=$(dirname "$granmod"):$PATH
[ "$(complete_words granmod export-)" = "export-lammps export-vtk export-xyz" ] \
  || fail "commands: '$(complete_words granmod export-)'"
[ "$(complete_words granmod pack --mu)" = "--mu-prep" ] || fail "options: '$(complete_words granmod pack --mu)'"
[ "$(complete_words granmod probe --mode '')" = "volume shear tensor" ] || fail "choices: --mode"
[ "$(complete_words granmod pack --sizes '')" = "identical two uniform lognormal file" ] || fail "choices: --sizes"
[ "$(complete_words granmod import --from lammps-da)" = "lammps-data" ] || fail "choices: --from"
touch "$work/packing.json"
(cd "$work" && [ "$(complete_words granmod probe pack)" = "packing.json" ]) || fail "file names"
finish "man pages and completion"
