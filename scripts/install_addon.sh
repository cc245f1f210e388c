#!/usr/bin/env bash
# Installs the add-on into Blender the way a user would, with the pipcore module built for Blender's Python:
#   Blender 4.2+  as an extension (module bl_ext.user_default.pip_addon): the zip of make_addon_zip.py, through
#                 `blender --command extension install-file -r user_default -e`;
#   Blender 3.x   as a legacy add-on: python/pip_addon/ becomes <addons>/pip_addon/ (stale files removed, no
#                 __pycache__), with the module copied beside __init__.py.
# Either way a copy of the other kind left by an earlier install is removed, so one Blender has one add-on.
#
# Usage: bash scripts/install_addon.sh [BUILD_DIR]    (default: build; the module is BUILD_DIR/cpp/pipcore*.so)
# Blender says where <addons> is (as root: /root/.config/blender/3.4/scripts/addons).
set -euo pipefail
# shellcheck source=scripts/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

build_dir=${1:-$BUILD_DIR}
source_dir="$REPO/python/pip_addon"
readonly EXTENSION_REPO=user_default

# The module file for the system Python, e.g. pipcore.cpython-311-x86_64-linux-gnu.so: never a stale one left
# by a build for another interpreter.
find_module() {
  local suffix
  suffix=$("$SYSTEM_PYTHON" -c "import sysconfig; print(sysconfig.get_config_var('EXT_SUFFIX'))")
  module="$build_dir/cpp/pipcore$suffix"
  [[ -f $module ]] || die "$module not found: build first (bash scripts/setup.sh)"
}

# Sets addons_dir and extensions, and stops if Blender runs another Python than the one the module was built for.
query_blender() {
  local out blender_py module_py
  out=$(blender_query) || die "could not ask Blender for its add-on folder:"$'\n'"$out"
  addons_dir=$(marked_value PIP_ADDONS_DIR "$out")
  blender_py=$(marked_value PIP_BLENDER_PY "$out")
  extensions=$(marked_value PIP_EXTENSIONS "$out")
  blender_version=$(marked_value PIP_BLENDER_VERSION "$out")
  [[ -n $addons_dir && -n $blender_py ]] || die "Blender printed no add-on folder:"$'\n'"$out"
  module_py=$(sed -n 's/.*cpython-\([0-9]*\)-.*/\1/p' <<<"$(basename "$module")")
  [[ $blender_py == "$module_py" ]] ||
    die "Blender runs Python $blender_py but $(basename "$module") is for Python $module_py"
}

# Copies into a fresh folder beside the target, then swaps it in, so no file of an older version survives.
copy_addon() {
  local dest="$addons_dir/pip_addon"
  mkdir -p "$addons_dir"
  stage=$(mktemp -d "$addons_dir/.pip_addon.XXXXXX")
  trap 'rm -rf "$stage"' EXIT  # global: the trap runs after this function has returned
  tar -C "$(dirname "$source_dir")" --exclude=__pycache__ --exclude='*.pyc' --exclude='*.so' \
    -cf - "$(basename "$source_dir")" | tar -C "$stage" -xf -
  cp "$module" "$REPO/README.md" "$stage/pip_addon/"  # the README: the add-on's preferences open it
  rm -rf "$dest"
  mv "$stage/pip_addon" "$dest"
  log "installed $dest ($(find "$dest" -type f | wc -l) files, module $(basename "$module"))"
}

# Builds the zip with this build's module and installs it as an extension; `install-file` replaces an older
# version of the same id.
install_extension() {
  local zip="$build_dir/pip_addon-extension.zip" out
  "$SYSTEM_PYTHON" "$REPO/scripts/make_addon_zip.py" --module "$module" --output "$zip" >/dev/null
  rm -rf "$addons_dir/pip_addon"
  out=$(blender --command extension install-file -r "$EXTENSION_REPO" -e "$zip" 2>&1 \
    </dev/null) || die "Blender $blender_version did not install $zip as an extension:"$'\n'"$out"
  log "installed extension bl_ext.$EXTENSION_REPO.pip_addon into Blender $blender_version" \
    "(module $(basename "$module"))"
}

main() {
  [[ -d $source_dir ]] || die "$source_dir not found"
  [[ -f $source_dir/__init__.py ]] || warn "$source_dir/__init__.py is missing: Blender will not list the add-on"
  find_module
  query_blender
  if ((extensions)); then install_extension; else copy_addon; fi
}

main
