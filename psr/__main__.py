import signal
import sys


def _before_main(signum, frame):  # Ctrl-C while the libraries load: nothing has been done
    print("psr: interrupted: nothing written", file=sys.stderr)
    sys.exit(128 + signum)


signal.signal(signal.SIGINT, _before_main)
signal.signal(signal.SIGTERM, _before_main)

from .cli import main  # noqa: E402

status = main()
# A signal after the command has finished must not turn its status into an interruption.
signal.signal(signal.SIGINT, signal.SIG_IGN)
signal.signal(signal.SIGTERM, signal.SIG_IGN)
sys.exit(status)
