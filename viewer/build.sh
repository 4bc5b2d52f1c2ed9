#!/usr/bin/env bash
# Rebuilds dist/three.min.js, the three.js bundle the plan viewer embeds, from the pinned
# package-lock.json: `viewer/build.sh` writes it and its checksum; `viewer/build.sh --check`
# rebuilds into a temporary file and fails unless it equals the committed bundle.
# cargo never runs this: the bundle is committed and included with include_str!.
set -euo pipefail
cd "$(dirname "$0")"
npm ci --no-audit --no-fund --silent
version=$(node -p 'JSON.parse(require("fs").readFileSync("node_modules/three/package.json")).version')
esbuild_version=$(node -p 'JSON.parse(require("fs").readFileSync("node_modules/esbuild/package.json")).version')
out=dist/three.min.js
[[ "${1:-}" == "--check" ]] && out=$(mktemp)
banner_file=$(mktemp)
{
  echo "/*! three.js ${version} (https://threejs.org), the parts listed in viewer/three-entry.js,"
  echo " bundled and minified by viewer/build.sh with esbuild ${esbuild_version}."
  echo
  cat node_modules/three/LICENSE
  echo "*/"
} > "$banner_file"
npx esbuild three-entry.js --bundle --minify --format=iife --global-name=THREE \
  --legal-comments=none --target=es2020 --log-level=warning --outfile="$out.body"
cat "$banner_file" "$out.body" > "$out"
rm -f "$out.body" "$banner_file"
if [[ "${1:-}" == "--check" ]]; then
  if cmp -s "$out" dist/three.min.js; then
    echo "dist/three.min.js is what build.sh makes"
    rm -f "$out"
  else
    echo "dist/three.min.js differs from what build.sh makes ($out)" >&2
    exit 1
  fi
else
  sha256sum dist/three.min.js | cut -d' ' -f1 > dist/three.min.js.sha256
  echo "wrote dist/three.min.js ($(wc -c < dist/three.min.js) bytes), sha256 $(cat dist/three.min.js.sha256)"
fi
