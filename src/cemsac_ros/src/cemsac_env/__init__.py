'''Serve a Python environment to cemsac_trainer over the env server contract (docs/env_contract.md).

    from cemsac_env import serve
    serve(MyEnv, env_id='MyTask-v0', max_episode_steps=200)

MyEnv() must make an object with reset(seed) -> observation and
step(action) -> (observation, reward, terminated, truncated, info), Gym's shape, and its action
box (action_space.low/high or action_low/action_high). See cemsac_env.server.
'''
from cemsac_env.server import EnvServer, GymnasiumAdapter, serve

__all__ = ['EnvServer', 'GymnasiumAdapter', 'serve']
