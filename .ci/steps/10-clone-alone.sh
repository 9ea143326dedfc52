#!/usr/bin/env bash
# .ci/steps/10-clone-alone.sh -- the README's two commands, exactly as README.md gives them, on a clone of this
# checkout's HEAD in a fresh temporary folder with nothing beside it (no ../shared, no other checkout): what a
# user's clone does. The demo command first, then the test command. Uncommitted changes are not in the clone.
# The commands run as they are; CTEST_PARALLEL_LEVEL in their environment has ctest run as many tests at once as
# there are cores, as .ci/run's other steps do (the README's ctest alone runs one at a time). About 3 minutes on 2
# cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
rev=$(git rev-parse HEAD)
[ -z "$(git status --porcelain --untracked-files=no)" ] || echo "10-clone-alone: uncommitted changes are not tested"
# the README's commands: the indented lines that start with the setup script (the demo, then the tests)
mapfile -t cmds < <(grep -E '^    scripts/setup-debian\.sh && ' README.md | sed 's/^    //')
if [ ${#cmds[@]} -ne 2 ] || [[ ${cmds[0]} != *"ltcir demo"* ]] || [[ ${cmds[1]} != *"ctest "* ]]; then
  echo "10-clone-alone: README.md should give the demo command, then the test command; found:"
  printf '  %s\n' "${cmds[@]}"
  exit 1
fi
tmp=$(mktemp -d "${TMPDIR:-/tmp}/ltcir-clone.XXXXXX")
dst=$tmp/x/ltcir
mkdir -p "$tmp/x"
git clone --quiet --no-checkout "$PWD" "$dst"
git -C "$dst" checkout --quiet --detach "$rev"
if [ -e "$dst/../shared" ] || [ -e "$dst/../../shared" ]; then echo "10-clone-alone: $tmp has a shared/"; exit 1; fi
cd "$dst"
for c in "${cmds[@]}"; do
  echo "10-clone-alone: in $dst at ${rev:0:12}: $c"
  CTEST_PARALLEL_LEVEL=$(nproc 2>/dev/null || echo 2) bash -euo pipefail -c "$c"
done
test -s ltcir-demo/demo.exr && test -s ltcir-demo/demo.png
cd /
rm -rf "$tmp"
echo "10-clone-alone: the README's commands pass on a lone clone"
