# Bash completion for granmod: the commands, each command's options (read from its --help, so
# they never go stale), the choices of the options that list them, and file names.
# Installed as share/bash-completion/completions/granmod; or: source this file.
_granmod() {
  local cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD-1]} tool=${COMP_WORDS[0]}
  if [ "$COMP_CWORD" -eq 1 ]; then
    local commands
    commands=$("$tool" --help 2>/dev/null | sed -n '/^Subcommands:/,$ s/^  \([a-z][a-z-]*\) .*/\1/p')
    mapfile -t COMPREPLY < <(compgen -W "$commands -V --version --help" -- "$cur")
    return
  fi
  local command=${COMP_WORDS[1]} help
  help=$("$tool" "$command" --help 2>/dev/null)
  if [[ $cur == -* ]]; then
    mapfile -t COMPREPLY < <(compgen -W "$(grep -o -- '--[a-z][a-z0-9-]*' <<<"$help" | sort -u)" -- "$cur")
    return
  fi
  # An option whose help lists its choices ("a, b or c", "Sizes: a; b; c", each maybe with a
  # remark in parentheses): those words.
  if [[ $prev == --* ]]; then
    local text choices
    text=$(grep -E -- "^ +$prev( |,|=)" <<<"$help" | head -n 1 | sed -E 's/^ +[^ ]+ +[A-Z]+(=[^ ]*)? +//')
    text=$(sed -e ':a' -e 's/([^()]*)//g' -e 'ta' -e 's/^[^:]*: //' <<<"$text")
    local word='[a-z0-9][a-zA-Z0-9:-]*'
    choices=$(grep -oE "^$word( *[,;] *$word)*( *,? +or +$word)" <<<"$text" \
      || grep -oE "^$word( *; *$word)+" <<<"$text" || grep -oE "^$word( *, *$word)+ *(;|\$)" <<<"$text")
    if [ -n "$choices" ]; then
      mapfile -t COMPREPLY < <(compgen -W "$(sed -E 's/[,;]/ /g; s/ or / /g' <<<"$choices")" -- "$cur")
      return
    fi
  fi
  mapfile -t COMPREPLY < <(compgen -f -- "$cur")
}
complete -o filenames -o bashdefault -F _granmod granmod
