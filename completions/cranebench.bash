# bash completion for cranebench                                        -*- shell-script -*-
# Installed as <prefix>/share/bash-completion/completions/cranebench (loaded on demand by
# bash-completion); or source it from ~/.bashrc. Completes the subcommands, each subcommand's
# options, the shipped scenario names (run, validate) and gain-set names (--gains), the controller
# names (--controllers, comma-separated) and the kinds of `schema`, directories after --out and for
# merge, files otherwise. Every name comes from the binary being completed: no list is written here.
# The shipped names are the *.json files of the folders `cranebench list` prints: the same folders
# the binary being completed reads (CRANEBENCH_DATA_DIR, its share/cranebench, or its source tree).
# tests/install/test_completion.sh checks the option lists against `cranebench <sub> --help`.
# shellcheck disable=SC2207  # COMPREPLY=($(compgen ...)): the completion idiom; words have no spaces

_cranebench_subcommands="run validate list sweep merge tune check analyze schema"

# The options of a subcommand ("" for the top level), as `cranebench <sub> --help` lists them.
_cranebench_options() {
  case $1 in
    "") echo "-h --help --version" ;;
    run) echo "-h --help --controllers --gains -j --jobs -o --out --trace-every --integrator --set --isolate --no-isolate --run-timeout -q --quiet" ;;
    validate) echo "-h --help --integrator --set --print-resolved" ;;
    list) echo "-h --help" ;;
    sweep) echo "-h --help -j --jobs -o --out --shard --trace-every --integrator --isolate --no-isolate --run-timeout -q --quiet --check" ;;
    merge) echo "-h --help -o --out --allow-incomplete" ;;
    tune) echo "-h --help -j --jobs -o --out --check --integrator --isolate --no-isolate --run-timeout -q --quiet" ;;
    check) echo "-h --help --baseline --update --description --command --allow-extra --allow-missing" ;;
    analyze) echo "-h --help --gains --rope-length --place --write-gains --json" ;;
    schema) echo "-h --help --markdown --controllers" ;;
  esac
}

# The options that take a value: the next word is that value.
_cranebench_takes_value() {
  case $1 in
    --controllers | --gains | -j | --jobs | -o | --out | --trace-every | --integrator | --set | --shard | \
      --run-timeout | --baseline | --description | --command | --rope-length | --place | --write-gains)
      return 0 ;;
  esac
  return 1
}

# The names of the *.json files (schemas aside) of the shipped folder of that kind (scenarios or
# gains), for the binary $1.
_cranebench_shipped() {
  local binary=$1 kind=$2 dir line file
  while IFS= read -r line; do
    case $line in
      "scenarios ("*"):") [[ $kind == scenarios ]] && dir=${line#scenarios (} ;;
      "gain sets ("*"):") [[ $kind == gains ]] && dir=${line#gain sets (} ;;
    esac
  done < <("$binary" list 2>/dev/null)
  [[ -n ${dir-} ]] || return 0
  dir=${dir%):}
  for file in "$dir"/*.json; do
    [[ -f $file && $file != *.schema.json ]] || continue
    file=${file##*/}
    echo "${file%.json}"
  done
}

# The integrator names, as `cranebench run --help` lists them after --integrator, for the binary $1.
_cranebench_integrators() {
  "$1" run --help 2>/dev/null |
    sed -n 's/.*--integrator [A-Z]*.*replacing[^:]*: \([^(]*\) (.*/\1/p' | tr -d ','
}

# The controller names, as `cranebench run --help` lists them after --controllers (the law table),
# for the binary $1.
_cranebench_controllers() {
  "$1" run --help 2>/dev/null |
    sed -n 's/.*--controllers [A-Z]*.*Comma-separated: \([^ ]*\) .*/\1/p' | tr ',' ' '
}

# The file kinds of `cranebench schema`, as its --help lists them ("kind TEXT:{a,b}"), for the
# binary $1.
_cranebench_schema_kinds() {
  "$1" schema --help 2>/dev/null | sed -n 's/^ *kind [A-Z]*:{\([^}]*\)}.*/\1/p' | tr ',' ' '
}

# Files matching $cur, appended to COMPREPLY: all, those with extension $1 and folders, or folders
# alone (-d).
_cranebench_files() {
  if declare -F _filedir > /dev/null; then
    _filedir "$@"
  else
    compopt -o filenames 2> /dev/null
    local IFS=$'\n'
    if [[ ${1-} == -d ]]; then
      COMPREPLY+=($(compgen -d -- "$cur"))
    elif [[ -n ${1-} ]]; then  # files with that extension, and folders
      COMPREPLY+=($(compgen -f -X "!*.$1" -- "$cur") $(compgen -d -- "$cur"))
    else
      COMPREPLY+=($(compgen -f -- "$cur"))
    fi
  fi
}

_cranebench() {
  local cur prev words cword split=false
  if declare -F _init_completion > /dev/null; then
    _init_completion -s || return
  else
    words=("${COMP_WORDS[@]}")
    cword=$COMP_CWORD
    cur=${COMP_WORDS[COMP_CWORD]}
    prev=${COMP_WORDS[COMP_CWORD - 1]}
    # --opt=value: bash makes '=' a word of its own (COMP_WORDBREAKS)
    if [[ $prev == = && $cword -ge 2 ]]; then
      prev=${COMP_WORDS[COMP_CWORD - 2]}
      split=true
    elif [[ $cur == = ]]; then
      cur=""
      split=true
    fi
  fi
  COMPREPLY=()

  local binary=${words[0]/#\~/${HOME-}}
  command -v "$binary" > /dev/null 2>&1 || binary=cranebench

  # The subcommand: the first word after the program that is not an option.
  local sub="" i
  for ((i = 1; i < cword; i++)); do
    if [[ ${words[i]} != -* ]]; then
      sub=${words[i]}
      break
    fi
  done

  # The value of an option.
  if [[ -n $sub ]] && { $split || _cranebench_takes_value "$prev"; }; then
    case $prev in
      --gains)
        COMPREPLY=($(compgen -W "$(_cranebench_shipped "$binary" gains)" -- "$cur"))
        _cranebench_files json
        ;;
      --controllers)
        local prefix=""
        [[ $cur == *,* ]] && prefix=${cur%,*},
        COMPREPLY=($(compgen -P "$prefix" \
          -W "$(_cranebench_controllers "$binary")" -- "${cur##*,}"))
        compopt -o nospace 2> /dev/null
        ;;
      --integrator)
        COMPREPLY=($(compgen -W "$(_cranebench_integrators "$binary")" -- "$cur"))
        ;;
      -o | --out) _cranebench_files -d ;;
      --baseline | --write-gains) _cranebench_files json ;;
      *) ;;  # a number, a JSON pointer, a text: nothing to offer
    esac
    return
  fi

  if [[ -z $sub ]]; then
    if [[ $cur == -* ]]; then
      COMPREPLY=($(compgen -W "$(_cranebench_options "")" -- "$cur"))
    else
      COMPREPLY=($(compgen -W "$_cranebench_subcommands" -- "$cur"))
    fi
    return
  fi

  if [[ $cur == -* ]]; then
    COMPREPLY=($(compgen -W "$(_cranebench_options "$sub")" -- "$cur"))
    return
  fi

  # A positional argument.
  case $sub in
    run | validate)
      COMPREPLY=($(compgen -W "$(_cranebench_shipped "$binary" scenarios)" -- "$cur"))
      _cranebench_files
      ;;
    sweep | tune | check) _cranebench_files json ;;
    merge) _cranebench_files -d ;;
    schema) COMPREPLY=($(compgen -W "$(_cranebench_schema_kinds "$binary")" -- "$cur")) ;;
    *) ;;  # list and analyze take no positional argument
  esac
} &&
  complete -F _cranebench cranebench
