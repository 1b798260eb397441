#!/usr/bin/python3
"""A small HTTP/1.1 file server with faults on demand, for HttpStoreTest.

Serves FOLDER on 127.0.0.1 (loopback only) at a free port, printed alone on
the first line of stdout. Keep-alive, HEAD and single byte ranges
("bytes=a-b", "bytes=a-", "bytes=-n"). Faults, per path (the request path
without its query):

  --fail-first N     answer 500 to the first N requests
  --drop-first N     break the first N requests, as --drop-mode says:
                       body     (headers and half the body, then close)
                       nothing  (close without an answer)
                       reset    (close with a TCP reset, no answer)
  --status PATH=CODE answer CODE (repeatable), e.g. /a.bin=401
  --slow SECONDS     sleep before answering
  --stall SECONDS    send the headers, then sleep before the body
  --ignore-range     answer 200 with the whole body to range requests
  --shift-range      answer a range request with the bytes one further on
  --no-length        send no Content-Length: the body ends when the
                     connection closes
  --redirect PREFIX  answer 302 to paths starting with PREFIX, pointing at
                     the path without it
  --log FILE         one JSON line per request: method, path, range,
                     concurrent (requests being served, this one included),
                     peer (the client's port: one per connection)

Exits when stdin closes (with --watch-stdin) or after --lifetime seconds.
Python standard library only; run with /usr/bin/python3.
"""

import argparse
import json
import os
import socket
import struct
import sys
import threading
import time
import urllib.parse
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


class State:
    def __init__(self, args):
        self.args = args
        self.root = os.path.realpath(args.folder)
        self.statuses = {}
        for item in args.status:
            path, _, code = item.rpartition("=")
            self.statuses[path] = int(code)
        self.lock = threading.Lock()
        self.counts = {}
        self.concurrent = 0
        self.log = open(args.log, "a", encoding="utf-8") if args.log else None

    def begin(self, method, raw_path, path, range_header, peer):
        with self.lock:
            self.concurrent += 1
            count = self.counts.get(path, 0)
            self.counts[path] = count + 1
            if self.log:
                entry = {"method": method, "path": raw_path, "range": range_header,
                         "concurrent": self.concurrent, "peer": peer, "time": time.monotonic()}
                self.log.write(json.dumps(entry) + "\n")
                self.log.flush()
            return count

    def end(self):
        with self.lock:
            self.concurrent -= 1


def parse_range(header, size):
    """(start, end) inclusive, None for no usable range, "unsatisfiable"."""
    if not header or not header.startswith("bytes=") or "," in header:
        return None
    first, _, last = header[6:].strip().partition("-")
    try:
        if first == "":
            n = int(last)
            if n == 0:
                return "unsatisfiable"
            return (max(0, size - n), size - 1) if size else "unsatisfiable"
        start = int(first)
        end = int(last) if last else size - 1
    except ValueError:
        return None
    if end < start:
        return None
    if start >= size:
        return "unsatisfiable"
    return (start, min(end, size - 1))


class Handler(BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"
    server_version = "thinvol-test"
    # Headers and body leave in separate writes: without this, Nagle and the
    # client's delayed ACK add 40 ms to every keep-alive request.
    disable_nagle_algorithm = True

    def log_message(self, *args):
        pass

    def do_HEAD(self):
        self.serve(head=True)

    def do_GET(self):
        self.serve(head=False)

    def serve(self, head):
        state = self.server.state
        args = state.args
        raw_path = self.path
        path = urllib.parse.urlsplit(raw_path).path
        count = state.begin(self.command, raw_path, path, self.headers.get("Range"),
                            self.client_address[1])
        ended = False

        def finish():
            nonlocal ended
            if not ended:
                ended = True
                state.end()

        try:
            if args.slow > 0:
                time.sleep(args.slow)
            if count < args.drop_first and args.drop_mode != "body":
                finish()
                self.drop(reset=args.drop_mode == "reset")
                return
            if args.redirect and path.startswith(args.redirect):
                finish()
                self.send_response(302)
                self.send_header("Location", raw_path[len(args.redirect) - 1:])
                self.send_header("Content-Length", "0")
                self.end_headers()
                return
            if path in state.statuses or count < args.fail_first:
                code = state.statuses.get(path, 500)
                finish()
                self.reply_error(code, head)
                return
            data = self.read_file(path)
            if data is None:
                finish()
                self.reply_error(404, head)
                return
            self.reply_data(data, head, count, finish)
        finally:
            finish()

    def read_file(self, path):
        root = self.server.state.root
        full = os.path.realpath(os.path.join(root, urllib.parse.unquote(path).lstrip("/")))
        if not (full == root or full.startswith(root + os.sep)) or not os.path.isfile(full):
            return None
        with open(full, "rb") as f:
            return f.read()

    def reply_error(self, code, head):
        body = b"error %d\n" % code
        self.send_response(code)
        self.send_header("Content-Type", "text/plain")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        if not head:
            self.wfile.write(body)

    def reply_data(self, data, head, count, finish):
        args = self.server.state.args
        size = len(data)
        span = None if args.ignore_range else parse_range(self.headers.get("Range"), size)
        if span == "unsatisfiable":
            finish()
            self.send_response(416)
            self.send_header("Content-Range", "bytes */%d" % size)
            self.send_header("Content-Length", "0")
            self.end_headers()
            return
        if span is None:
            self.send_response(200)
            body = data
        else:
            if args.shift_range and span[1] + 1 < size:
                span = (span[0] + 1, span[1] + 1)
            self.send_response(206)
            body = data[span[0]:span[1] + 1]
            self.send_header("Content-Range", "bytes %d-%d/%d" % (span[0], span[1], size))
        self.send_header("Content-Type", "application/octet-stream")
        self.send_header("Accept-Ranges", "bytes")
        if args.no_length:
            finish()
            self.send_header("Connection", "close")
            self.end_headers()
            if not head:
                self.wfile.write(body)
            self.close_connection = True
            return
        self.send_header("Content-Length", str(len(body)))
        half = len(body) // 2
        if count < args.drop_first and args.drop_mode == "body":
            finish()
            self.end_headers()
            if not head:
                self.wfile.write(body[:half])
                self.wfile.flush()
            self.close_connection = True
            return
        if args.stall > 0 and not head:
            self.end_headers()
            self.wfile.flush()
            time.sleep(args.stall)
            finish()
            self.wfile.write(body)
            return
        # Counted out before the answer leaves: a client that saw it may start
        # its next request at once, and must not find this one still counted.
        finish()
        self.end_headers()
        if not head:
            self.wfile.write(body)

    def drop(self, reset):
        if reset:
            self.connection.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER,
                                       struct.pack("ii", 1, 0))
        self.close_connection = True


class Server(ThreadingHTTPServer):
    daemon_threads = True
    request_queue_size = 256

    def handle_error(self, request, client_address):
        pass  # clients that hang up early are part of the tests


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder")
    parser.add_argument("--fail-first", type=int, default=0)
    parser.add_argument("--drop-first", type=int, default=0)
    parser.add_argument("--drop-mode", choices=["body", "nothing", "reset"], default="body")
    parser.add_argument("--status", action="append", default=[])
    parser.add_argument("--slow", type=float, default=0.0)
    parser.add_argument("--stall", type=float, default=0.0)
    parser.add_argument("--ignore-range", action="store_true")
    parser.add_argument("--shift-range", action="store_true")
    parser.add_argument("--no-length", action="store_true")
    parser.add_argument("--redirect", default="")
    parser.add_argument("--log", default="")
    parser.add_argument("--watch-stdin", action="store_true")
    parser.add_argument("--lifetime", type=float, default=300.0)
    args = parser.parse_args()

    server = Server(("127.0.0.1", 0), Handler)
    server.state = State(args)
    print(server.server_address[1], flush=True)

    def watch_stdin():
        while sys.stdin.buffer.read(4096):
            pass
        os._exit(0)

    if args.watch_stdin:
        threading.Thread(target=watch_stdin, daemon=True).start()
    threading.Timer(args.lifetime, lambda: os._exit(0)).start()
    server.serve_forever()


if __name__ == "__main__":
    main()
