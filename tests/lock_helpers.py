"""A directory's run lock held by another thread of this process, for the tests that check a
second run into it is refused (wave_actuator_ocp.result_dir.hold_lock)."""
import threading
from contextlib import contextmanager


@contextmanager
def held_by_another_thread(d, command: str, timeout_s: float = 10.0):
    """Within the block, another thread holds ``d``'s lock for ``command``; released after."""
    from wave_actuator_ocp.result_dir import hold_lock, run_scope
    held, done = threading.Event(), threading.Event()

    def hold():
        with run_scope():
            hold_lock(d, command)
            held.set()
            done.wait(timeout_s)
    t = threading.Thread(target=hold)
    t.start()
    try:
        assert held.wait(timeout_s)
        yield
    finally:
        done.set()
        t.join()
