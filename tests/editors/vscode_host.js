// Runs the extension as VS Code would, with a stand-in for the `vscode` module, and prints what it showed.
// node vscode_host.js EXTENSION_DIR '["cmd", "arg"]'  ->  {"errors": [...], "started": true|false}
'use strict';
const Module = require('module');
const path = require('path');

const [extensionDir, commandJson] = process.argv.slice(2);
const errors = [];
// Values the client sends the server, which must be strings (pygls rejects an initialize without a client name).
// No folder is open, as when a single .cos file is opened.
const VALUES = {
    'vscode.version': '1.82.0', 'vscode.env.appName': 'Visual Studio Code', 'vscode.env.language': 'en',
    'vscode.workspace.workspaceFolders': undefined,
};

// Every API the language client touches: a callable, constructible object whose members are more of
// the same, except the few whose answers matter here.
function stub(name) {
    return new Proxy(function () {}, {
        get(_, key) {
            if (key === 'then') return undefined; // not a promise
            if (key === Symbol.iterator) return function* () {}; // empty lists (open documents, folders)
            const member = `${name}.${String(key)}`;
            return member in VALUES ? VALUES[member] : stub(member);
        },
        apply(_, __, args) {
            if (name === 'vscode.window.showErrorMessage') {
                errors.push(args[0]);
                return Promise.resolve(undefined);
            }
            if (name === 'vscode.workspace.getConfiguration') {
                return { get: (key, fallback) => (key === 'server.command' ? JSON.parse(commandJson) : fallback) };
            }
            return stub(`${name}()`);
        },
        construct: () => stub(`new ${name}`),
    });
}

const vscode = stub('vscode');
const resolve = Module._resolveFilename;
Module._resolveFilename = function (request, ...rest) {
    return request === 'vscode' ? 'vscode' : resolve.call(this, request, ...rest);
};
require.cache.vscode = { id: 'vscode', filename: 'vscode', loaded: true, exports: vscode };

// A failed start leaves a few of the language client's promises rejected with no handler; the
// extension host logs those, so they must not end this process either.
process.on('unhandledRejection', () => {});

(async () => {
    const extension = require(path.resolve(extensionDir, 'extension.js'));
    await extension.activate({ subscriptions: [] });
    const started = errors.length === 0;
    await extension.deactivate(); // a running server gets shutdown and exit
    process.stdout.write(JSON.stringify({ errors, started }));
    process.exit(0);
})();
