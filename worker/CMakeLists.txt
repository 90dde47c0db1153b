# worker/ targets
