#!/usr/bin/env bash
# Makes the built Python module (build/python/hfdem) importable by Debian's interpreter,
# /usr/bin/python3: a hfdem.pth file naming build/python in its site-packages (the
# module stays in the build tree, so a rebuild is picked up). Run as root after the build;
# without a built module it says so and does nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
module_dir="$(pwd)/build/python"
if ! ls "$module_dir"/hfdem/_hfdem*.so >/dev/null 2>&1; then
    echo "install-python-module: no built module in $module_dir (is pybind11-dev installed?)" >&2
    exit 0
fi
site_dir="$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])')"
mkdir -p "$site_dir"
echo "$module_dir" > "$site_dir/hfdem.pth"
/usr/bin/python3 -c 'import hfdem' && echo "install-python-module: import hfdem works ($site_dir/hfdem.pth)"
