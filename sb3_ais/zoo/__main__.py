"""
``python -m sb3_ais.zoo train|enjoy [rl_zoo3 flags]`` (console script ``sb3-ais-zoo``): rl_zoo3 with ``ais_ppo`` and
``gru_ppo`` registered. Every flag is rl_zoo3's and is forwarded unchanged.
"""

import sys

USAGE = "usage: python -m sb3_ais.zoo {train,enjoy} [rl_zoo3 arguments]   (see: python -m sb3_ais.zoo train --help)"


def main(argv: list[str] | None = None) -> None:
    """
    Dispatch to rl_zoo3's ``train`` or ``enjoy`` after registering the sb3-ais algorithms.

    :param argv: command-line arguments (default: ``sys.argv[1:]``)
    """
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] not in ("train", "enjoy"):
        print(USAGE, file=sys.stderr)
        raise SystemExit(2)
    command, rest = args[0], args[1:]

    from sb3_ais.zoo import register_with_zoo, with_default_config, with_gym_packages

    register_with_zoo()
    if command == "train":
        from rl_zoo3.train import train

        sys.argv = ["rl_zoo3.train", *with_default_config(with_gym_packages(rest))]
        train()
    else:
        from rl_zoo3.enjoy import enjoy

        sys.argv = ["rl_zoo3.enjoy", *with_gym_packages(rest)]
        enjoy()


if __name__ == "__main__":
    main()
