"""
``python -m sb3_ais.zoo train|enjoy [rl_zoo3 flags]`` (console script ``sb3-ais-zoo``): rl_zoo3 with ``ais_ppo`` and
``gru_ppo`` registered. Every flag is rl_zoo3's and is forwarded unchanged, except one of sb3-ais's own:
``train --memory-entry`` trains the env with the config file's shared memory entry (``popgym``, or
``popgym_box_actions`` for continuous actions) whatever its id, e.g. a partially observed task of your own.
"""

import sys

USAGE = (
    "usage: python -m sb3_ais.zoo {train,enjoy} [rl_zoo3 arguments]   (see: python -m sb3_ais.zoo train --help)\n"
    "       python -m sb3_ais.zoo train --memory-entry [rl_zoo3 arguments]   (the shared memory entry for any env)"
)
MEMORY_ENTRY_FLAG = "--memory-entry"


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

    from sb3_ais.zoo import register_with_zoo, use_memory_entry_for_any_env, with_default_config, with_gym_packages, zoo_flags

    register_with_zoo()
    if MEMORY_ENTRY_FLAG in rest and command != "train":
        raise SystemExit(f"{MEMORY_ENTRY_FLAG} is a train flag (enjoy reads the trained model's own config)")
    if command == "train":
        from rl_zoo3.train import train

        memory_entry = MEMORY_ENTRY_FLAG in rest
        rest = with_default_config(with_gym_packages([arg for arg in rest if arg != MEMORY_ENTRY_FLAG]))
        config = zoo_flags(rest).conf_file
        if memory_entry and not (config or "").endswith((".yml", ".yaml")):
            raise SystemExit(f"{MEMORY_ENTRY_FLAG} reads the shared entry of a yaml config file (--conf-file), got {config!r}")
        use_memory_entry_for_any_env(memory_entry)
        sys.argv = ["rl_zoo3.train", *rest]
        train()
    else:
        from rl_zoo3.enjoy import enjoy

        sys.argv = ["rl_zoo3.enjoy", *with_gym_packages(rest)]
        enjoy()


if __name__ == "__main__":
    main()
