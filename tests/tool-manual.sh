#!/bin/sh
# tbn(1) matches the command: every subcommand that tbn --help lists has a
# section in the page, and every option a subcommand's --help lists is
# described there. Runs $TBN_TOOL when set, else the build's tools/tbn.
set -eu
tool=${TBN_TOOL:-${top_builddir:-.}/tools/tbn}
page=${top_srcdir:-.}/doc/man/tbn.1
[ -x "$tool" ] || { echo "no $tool (built without libpng): skipped"; exit 77; }
# The page's text with groff's escaped hyphens as plain ones.
text=$(sed 's/\\-/-/g' "$page")
status=0
commands=$("$tool" --help | awk '/^commands:/ { listing = 1; next } listing && NF { print $1 }')
[ -n "$commands" ] || { echo "tbn --help lists no commands"; exit 1; }
for command in $commands; do
    printf '%s\n' "$text" | grep -q "^\.SS $command\$" || { echo "tbn.1 has no section for $command"; status=1; }
    # A command this build left out (space and bake without Assimp) has no help to compare.
    if "$tool" "$command" --help 2>&1 >/dev/null | grep -q "built without"; then
        echo "tbn $command is not built here: its options not checked"
        continue
    fi
    options=$("$tool" "$command" --help | grep -o -- '--[a-z][a-z-]*' | sort -u)
    [ -n "$options" ] || { echo "tbn $command --help lists no options"; status=1; }
    for option in $options; do
        printf '%s\n' "$text" | grep -q -- "$option" || { echo "tbn.1 does not describe $command $option"; status=1; }
    done
done
exit $status
