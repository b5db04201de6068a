#!/usr/bin/env bash
# Rebuild src/locodyn/viewer/vendor/ from the npm registry: three.js (its module build and
# OrbitControls) bundled and minified into one script that defines the global THREE, with
# three.js's LICENSE and a note of the versions. Run by hand when three.js is upgraded:
#   tools/vendor_three.sh [THREE_VERSION]
set -euo pipefail
version="${1:-0.187.0}"
esbuild_version="0.28.2"
dest="$(cd "$(dirname "$0")/.." && pwd)/src/locodyn/viewer/vendor"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
npm init -y >/dev/null
npm install --no-audit --no-fund --silent "three@$version" "esbuild@$esbuild_version"
cat > entry.js <<'JS'
export * from 'three';
export { OrbitControls } from 'three/addons/controls/OrbitControls.js';
JS
# one IIFE (no import at view time): every three.js export and OrbitControls under THREE
node_modules/.bin/esbuild entry.js --bundle --minify --format=iife --global-name=THREE \
  --legal-comments=none --log-level=warning --outfile=three.min.js
mkdir -p "$dest"
{ printf '/* three.js r%s (https://threejs.org), MIT License: see LICENSE beside this file */\n' \
    "${version#0.}"; cat three.min.js; } > "$dest/three.min.js"
cp node_modules/three/LICENSE "$dest/LICENSE"
cat > "$dest/VERSION" <<NOTE
three $version (npm registry), module build and examples/jsm/controls/OrbitControls.js,
bundled and minified by esbuild $esbuild_version into three.min.js (global THREE);
rebuilt by tools/vendor_three.sh $version
NOTE
echo "wrote $dest: $(wc -c < "$dest/three.min.js") bytes"
