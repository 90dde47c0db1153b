# sim/ targets
