# coordinator/ targets
