"""What a live client receives: connects to a `--live` server as Foxglove Studio 1.x does
(WebSocket subprotocol `foxglove.websocket.v1`), subscribes to every channel, and for SECONDS
counts messages, bytes and time broadcasts per topic, per 100 ms window (bursts) and the
largest message.

    python3 live_stats.py ws://127.0.0.1:8765 [SECONDS]     (default 20)

Prints one line per topic (messages/s, mean and largest size) and the totals: messages/s,
KiB/s, the busiest 100 ms window, the gaps between windows with messages, and whether the
server advertised the `time` capability and how many time messages came.
"""

import asyncio
import json
import struct
import sys
import time

import websockets


async def main(url, seconds):
    per_topic = {}
    windows = {}
    times = []
    async with websockets.connect(url, subprotocols=["foxglove.websocket.v1"], max_size=None) as ws:
        info = json.loads(await ws.recv())
        caps = info.get("capabilities", [])
        topics = {}
        sub = 0
        start = time.monotonic()
        while time.monotonic() - start < seconds:
            try:
                msg = await asyncio.wait_for(ws.recv(), timeout=0.5)
            except asyncio.TimeoutError:
                continue
            except websockets.ConnectionClosed:
                seconds = max(time.monotonic() - start, 0.1)
                print(f"(the server closed the connection after {seconds:.1f} s)")
                break
            now = time.monotonic() - start
            if isinstance(msg, str):
                m = json.loads(msg)
                if m.get("op") == "advertise":
                    subs = []
                    for ch in m["channels"]:
                        sub += 1
                        topics[sub] = ch["topic"]
                        subs.append({"id": sub, "channelId": ch["id"]})
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                continue
            op = msg[0]
            if op == 1:
                sid, _ts = struct.unpack_from("<IQ", msg, 1)
                t = per_topic.setdefault(topics.get(sid, "?"), [0, 0, 0])
                t[0] += 1
                t[1] += len(msg)
                t[2] = max(t[2], len(msg))
                w = windows.setdefault(int(now * 10), [0, 0])
                w[0] += 1
                w[1] += len(msg)
            elif op == 2:
                times.append(struct.unpack_from("<Q", msg, 1)[0])
    total = sum(t[0] for t in per_topic.values())
    size = sum(t[1] for t in per_topic.values())
    print(f"capabilities: {caps}; time messages: {len(times)}"
          + (f", last {times[-1] / 1e9:.1f} s" if times else ""))
    for name, (n, b, mx) in sorted(per_topic.items()):
        print(f"  {name:22} {n / seconds:7.1f} msg/s  mean {b / max(n, 1):7.0f} B  max {mx:7d} B")
    busiest = max(windows.values(), default=[0, 0])
    filled = sorted(windows)
    gaps = [b - a for a, b in zip(filled, filled[1:])]
    print(f"  total {total / seconds:.1f} msg/s, {size / seconds / 1024:.1f} KiB/s; busiest 100 ms: "
          f"{busiest[0]} msgs, {busiest[1] / 1024:.1f} KiB; windows with messages {len(filled)}/"
          f"{int(seconds * 10)}; longest gap {max(gaps, default=0) * 100} ms")


if __name__ == "__main__":
    asyncio.run(main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 20))
