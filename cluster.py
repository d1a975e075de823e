import logging, os, sys, threading, time, faulthandler
faulthandler.dump_traceback_later(240, exit=True)
import rik.beyond.sweep as sw
logging.getLogger().addHandler(logging.FileHandler("/tmp/rev-last/cluster.log"))
logging.getLogger().setLevel(logging.INFO)
def noise(i):
    while True:
        logging.getLogger(f"noise{i}").info("x" * 200)
for i in range(3):
    threading.Thread(target=noise, args=(i,), daemon=True).start()
for r in range(20):
    t = time.time()
    c = sw.local_cluster(2)
    assert c.submit(lambda: 1 + 1).result(timeout=60) == 2
    c.close()
    print(r, round(time.time() - t, 2), flush=True)
print("all done")
os._exit(0)
