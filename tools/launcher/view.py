"""`flotilla view RUN_DIR [--port P]`: a finished run in the web view, with a time slider. Serves the
page of gateway/view/web/ (the same files the gateway builds in) and RUN_DIR/view.jsonl (the
states the gateway wrote, 5 a second) on http://127.0.0.1:P/?run until Ctrl-C. Standard library
only (http.server); loopback only."""

import functools
import http.server
import os

from launcher import paths
from launcher.common import EXIT_OK, UsageError

WEB_DIR = os.path.join(paths.REPO_ROOT, "gateway", "view", "web")
PAGES = {"/": "index.html", "/index.html": "index.html", "/view.js": "view.js", "/view.css": "view.css"}


def add_parser(subparsers):
    p = subparsers.add_parser(
        "view", help="open a finished run in the web view (a time slider over its states)",
        description="Serve the web view of a finished run (RUN_DIR/view.jsonl) on 127.0.0.1 until Ctrl-C.",
        epilog="Exit codes: 0 stopped by Ctrl-C, 2 no view.jsonl in RUN_DIR or the port is taken.")
    p.add_argument("run_dir", metavar="RUN_DIR", help="a run's output folder (tools/flotilla run --out)")
    p.add_argument("--port", type=int, default=8090, metavar="P", help="the port on 127.0.0.1 (default 8090; 0: any free one)")
    p.set_defaults(func=cmd_view)


class _Handler(http.server.BaseHTTPRequestHandler):
    def __init__(self, *args, run_file, **kwargs):
        self.run_file = run_file
        super().__init__(*args, **kwargs)

    def do_GET(self):  # noqa: N802 (http.server's name)
        path = self.path.split("?", 1)[0]
        if path == "/view.jsonl":
            file, kind = self.run_file, "application/x-ndjson"
        elif path in PAGES:
            name = PAGES[path]
            file = os.path.join(WEB_DIR, name)
            kind = {"html": "text/html", "js": "text/javascript", "css": "text/css"}[name.rsplit(".", 1)[1]]
        else:
            self.send_error(404)
            return
        with open(file, "rb") as f:
            body = f.read()
        self.send_response(200)
        self.send_header("Content-Type", kind + "; charset=utf-8")
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, *args):  # quiet: one line per request is noise here
        pass


def cmd_view(args):
    run_file = os.path.join(args.run_dir, "view.jsonl")
    if not os.path.isfile(run_file):
        raise UsageError(f"{run_file} does not exist: the gateway writes it during a run (tools/flotilla run --out DIR)")
    try:
        server = http.server.ThreadingHTTPServer(("127.0.0.1", args.port), functools.partial(_Handler, run_file=run_file))
    except OSError as e:
        raise UsageError(f"cannot listen on 127.0.0.1:{args.port}: {e.strerror}") from None
    print(f"view: http://127.0.0.1:{server.server_address[1]}/?run  ({run_file}; Ctrl-C to stop)", flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
    return EXIT_OK
