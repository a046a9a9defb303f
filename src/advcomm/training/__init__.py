"""From params to BenchMARL experiments: task, callbacks, policy files, stage runners."""
