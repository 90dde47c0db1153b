# control/ targets
