// The COSMOS extension: starts the COSMOS language server (`cosmos lsp`) for .cos files.
// Plain JavaScript, so that the folder is packaged as it is, with no build step.
'use strict';

const vscode = require('vscode');
const { CloseAction, LanguageClient } = require('vscode-languageclient/node');

const INSTALL_HINT = "Install it with: pip install 'cosmos-lang[lsp]', or set cosmos.server.command.";

let client;
let output; // one output channel for every server started, so that restarts do not add more

function serverCommand() {
    const command = vscode.workspace.getConfiguration('cosmos').get('server.command');
    const valid = Array.isArray(command) && command.length > 0
        && command.every((part) => typeof part === 'string' && part !== '');
    return valid ? command : undefined;
}

function showStartError(message) {
    void vscode.window.showErrorMessage(message, 'Open Settings').then((choice) => {
        if (choice === 'Open Settings') {
            void vscode.commands.executeCommand('workbench.action.openSettings', 'cosmos.server.command');
        }
    });
}

async function startClient() {
    const command = serverCommand();
    if (command === undefined) {
        showStartError('COSMOS: the setting cosmos.server.command must be a list of strings, such as ["cosmos", "lsp"].');
        return;
    }
    // No `transport` on purpose: with TransportKind.stdio the client would append `--stdio`
    // to the arguments; without one it talks over stdio and runs the command as written.
    const serverOptions = { command: command[0], args: command.slice(1) };
    let running = false;
    let defaults; // the client's default error handler, once the client exists
    const clientOptions = {
        documentSelector: [{ scheme: 'file', language: 'cosmos' }],
        outputChannel: output,
        // A server that exits before it answers (no [lsp] extra, say) is reported by showStartError,
        // not restarted five times over with a notification each time, as the defaults would.
        initializationFailedHandler: () => false,
        errorHandler: {
            error: (error, message, count) => defaults.error(error, message, count),
            closed: () => (running ? defaults.closed() : { action: CloseAction.DoNotRestart, handled: true }),
        },
    };
    const started = new LanguageClient('cosmos', 'COSMOS language server', serverOptions, clientOptions);
    defaults = started.createDefaultErrorHandler();
    client = started;
    try {
        await started.start();
        running = started.isRunning();
    } catch (error) {
        running = false;
    }
    if (!running) {
        client = undefined;
        showStartError(`COSMOS: the language server "${command.join(' ')}" could not be started `
            + `(the output "COSMOS language server" says why). ${INSTALL_HINT}`);
    }
}

async function stopClient() {
    const stopping = client;
    client = undefined;
    if (stopping !== undefined && stopping.needsStop()) {
        await stopping.stop();
    }
}

async function activate(context) {
    output = vscode.window.createOutputChannel('COSMOS language server');
    context.subscriptions.push(
        output,
        // A changed command takes effect at once: no window reload needed after fixing it.
        vscode.workspace.onDidChangeConfiguration(async (event) => {
            if (event.affectsConfiguration('cosmos.server.command')) {
                await stopClient();
                await startClient();
            }
        }),
    );
    await startClient();
}

function deactivate() {
    return stopClient();
}

module.exports = { activate, deactivate };
