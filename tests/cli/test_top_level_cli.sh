#!/usr/bin/env bash
# The tool's first word: -V and --version print the version; a word that names no command is
# refused with status 2, one line naming it and the commands there are; no word asks for one.
set -u
granmod=$1
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
for flag in -V --version; do
  out=$("$granmod" "$flag") || fail "$flag: status $?"
  [[ "$out" =~ ^granmod\ [0-9]+\.[0-9]+\.[0-9]+$ ]] || fail "$flag printed '$out'"
done
expect_usage_error "unknown command 'nosuch'" nosuch
expect_usage_error "predict" nosuch --help
expect_usage_error "subcommand" 
finish "top level"
