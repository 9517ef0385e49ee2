"""A stand-in language server for the extension's test: answers initialize and shutdown, logs each method."""

import json
import sys


def main(log_path: str) -> None:
    stdin, stdout = sys.stdin.buffer, sys.stdout.buffer
    with open(log_path, "a", encoding="utf-8") as log:
        while True:
            headers = {}
            while (line := stdin.readline().strip()):
                name, _, value = line.decode().partition(":")
                headers[name.lower()] = value.strip()
            if not headers:
                return  # stdin closed
            message = json.loads(stdin.read(int(headers["content-length"])))
            log.write(f"{message['method']} {sys.argv[2:]}\n")
            log.flush()
            if message["method"] in ("initialize", "shutdown"):
                result = {"capabilities": {}} if message["method"] == "initialize" else None
                body = json.dumps({"jsonrpc": "2.0", "id": message["id"], "result": result}).encode()
                stdout.write(b"Content-Length: %d\r\n\r\n%s" % (len(body), body))
                stdout.flush()
            elif message["method"] == "exit":
                return


if __name__ == "__main__":
    main(sys.argv[1])
