"""PyBullet's EGL renderer plugin (the GPU), loaded into a world's client."""

from __future__ import annotations

from pbtrack.errors import NotYetAvailableError
from pbtrack.world.bullet import pb, silenced
from pbtrack.world.world import World


def load_egl(world: World) -> None:
    """Load PyBullet's EGL renderer plugin into this world's client, once, or say why not.

    It must be loaded before the bodies are: the plugin draws only shapes created after it.
    """
    if world.memo.get("egl"):
        return
    try:
        import pkgutil

        egl = pkgutil.get_loader("eglRenderer")
        with silenced():  # the plugin prints its vendor on stdout
            plugin = (
                pb.loadPlugin(
                    egl.get_filename(), "_eglRendererPlugin", physicsClientId=world.client
                )
                if egl is not None
                else pb.loadPlugin("eglRendererPlugin", physicsClientId=world.client)
            )
    except Exception as exc:  # pragma: no cover (depends on the machine's GPU stack)
        raise NotYetAvailableError(f"camera.renderer: 'egl' could not be loaded ({exc})") from None
    if plugin < 0:
        raise NotYetAvailableError(
            "camera.renderer: 'egl' is not available on this machine (no EGL device); use 'tiny'"
        )
    world.memo["egl"] = True
