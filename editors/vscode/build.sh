#!/usr/bin/env bash
# Builds cosmos-lang-<version>.vsix here, with vscode-languageclient inside it.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
npm ci --no-audit --no-fund
# With its dependencies (no --no-dependencies): the extension needs vscode-languageclient at run time.
# (the project publishes no repository address for the extension: vsce would stop to ask)
npx --no-install vsce package --allow-missing-repository
