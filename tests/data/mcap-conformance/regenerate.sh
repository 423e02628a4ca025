#!/usr/bin/env bash
# Rebuild the suite's .mcap files with its own generator and check them against
# the SHA-256 of the repository's LFS pointers: regenerate.sh PATH_TO_FOXGLOVE_MCAP_CHECKOUT
set -euo pipefail
src=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
cp -r "$src/tests/conformance/." "$work/"
cd "$work"
cat > package.json <<'JSON'
{ "name": "conformance-inputs", "private": true, "type": "module",
  "dependencies": { "@mcap/core": "2.2.1", "@foxglove/crc": "0.0.3", "commander": "11.1.0", "tsx": "4.23.5" } }
JSON
npm install --no-audit --no-fund --loglevel=error
rm -rf out && npx tsx scripts/generate-inputs.ts --data-dir out
cd out
for f in */*.mcap; do
    want=$(grep -o 'sha256:[0-9a-f]*' "$src/tests/conformance/data/$f" | cut -d: -f2 || true)
    [ -z "$want" ] || [ "$(sha256sum "$f" | cut -d' ' -f1)" = "$want" ] || { echo "$f: not the file its LFS pointer names"; exit 1; }
    mkdir -p "$here/$(dirname "$f")"
    cp "$f" "$here/$f"
    cp "$src/tests/conformance/data/${f%.mcap}.json" "$here/${f%.mcap}.json"
done
echo "$(ls */*.mcap | wc -l) variants written to $here"
