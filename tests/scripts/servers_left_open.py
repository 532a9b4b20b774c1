"""A bare script under the yade launcher that does NOT close the servers (control for test_safety)."""
import time

print("started", flush=True)
time.sleep(6)
