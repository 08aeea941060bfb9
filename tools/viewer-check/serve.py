"""A static HTTP server that answers byte ranges (the viewer's remote-file source reads an MCAP
file by ranges): `serve(root_map, port)`, where root_map maps URL prefixes to directories."""

import os
import re
import threading
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer


def make_handler(mounts):
    class Handler(SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

        def translate_path(self, path):
            path = path.split("?", 1)[0].split("#", 1)[0]
            for prefix, root in mounts:
                if path == prefix or path.startswith(prefix.rstrip("/") + "/") or prefix == "/":
                    rel = path[len(prefix.rstrip("/")):].lstrip("/")
                    full = os.path.normpath(os.path.join(root, rel))
                    if full.startswith(os.path.normpath(root)):
                        return full
            return "/nonexistent"

        def end_headers(self):
            self.send_header("Access-Control-Allow-Origin", "*")
            self.send_header("Access-Control-Allow-Headers", "Range")
            self.send_header("Access-Control-Expose-Headers", "Content-Range, Content-Length, Accept-Ranges")
            self.send_header("Accept-Ranges", "bytes")
            self.send_header("Cache-Control", "no-store")
            super().end_headers()

        def do_GET(self):
            m = re.match(r"bytes=(\d*)-(\d*)$", self.headers.get("Range", ""))
            path = self.translate_path(self.path)
            if not m or not os.path.isfile(path):
                return super().do_GET()
            size = os.path.getsize(path)
            start = int(m.group(1)) if m.group(1) else max(0, size - int(m.group(2) or 0))
            end = int(m.group(2)) if m.group(1) and m.group(2) else size - 1
            end = min(end, size - 1)
            if start > end:
                self.send_response(416)
                self.send_header("Content-Range", f"bytes */{size}")
                self.end_headers()
                return
            self.send_response(206)
            self.send_header("Content-Type", self.guess_type(path))
            self.send_header("Content-Range", f"bytes {start}-{end}/{size}")
            self.send_header("Content-Length", str(end - start + 1))
            self.end_headers()
            with open(path, "rb") as f:
                f.seek(start)
                left = end - start + 1
                while left > 0:
                    chunk = f.read(min(left, 1 << 20))
                    if not chunk:
                        break
                    self.wfile.write(chunk)
                    left -= len(chunk)

    return Handler


def serve(mounts, port=0):
    """Starts the server on 127.0.0.1 in a thread; returns (server, port)."""
    server = ThreadingHTTPServer(("127.0.0.1", port), make_handler(mounts))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, server.server_address[1]
