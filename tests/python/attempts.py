"""What the test drivers of our FMI 3.0 FMUs share: trying a call the FMU
must refuse, and the right call after it."""


def attempt(messages, case, calls, then=None):
    """Runs `calls` (which should raise, the FMU refusing), printing
    `refused CASE MESSAGE` with the FMU's last log message in `messages`,
    or `accepted CASE`. After a refusal, runs `then` (the right call on the
    same instance) and prints `unusable CASE MESSAGE` if it fails."""
    messages.clear()
    try:
        calls()
    except Exception:
        print("\t".join(["refused", case, messages[-1] if messages else "-"]))
        if then is not None:
            try:
                then()
            except Exception as e:
                print("\t".join(["unusable", case, messages[-1] if messages else str(e)]))
        return
    print("\t".join(["accepted", case]))
