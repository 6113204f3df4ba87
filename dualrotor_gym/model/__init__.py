"""Compatibility package: the old flat ``model/`` paths, kept so existing code still runs.

Issue 10 split ``model/`` by topic; each old module here re-exports the public names of its
new home (nothing else lives here and no package module imports from here):

============================  ======================================
old path                      new path
============================  ======================================
``model.spec``                :mod:`dualrotor_gym.fe.spec`
``model.elements``            :mod:`dualrotor_gym.fe.elements`
``model.assembly``            :mod:`dualrotor_gym.fe.assembly`
``model.modal``               :mod:`dualrotor_gym.analysis.modal`
``model.campbell``            :mod:`dualrotor_gym.analysis.campbell`
``model.stability``           :mod:`dualrotor_gym.analysis.stability`
``model.harmonic``            :mod:`dualrotor_gym.analysis.harmonic`
``model.linear``              :mod:`dualrotor_gym.analysis.linear`
``model.seal``                :mod:`dualrotor_gym.dynamics.seal`
``model.excitation``          :mod:`dualrotor_gym.dynamics.excitation`
``model.reduction``           :mod:`dualrotor_gym.dynamics.reduction`
``model.integrate``           :mod:`dualrotor_gym.dynamics.integrate`
``model.results``             :mod:`dualrotor_gym.dynamics.results`
``model._seal_kernels``       :mod:`dualrotor_gym.kernels.seal` (private: no alias)
``model._integrate_kernels``  :mod:`dualrotor_gym.kernels.newmark` (private: no alias)
``model._env_*kernels``       :mod:`dualrotor_gym.envs._kernels` (private: no alias)
============================  ======================================
"""
