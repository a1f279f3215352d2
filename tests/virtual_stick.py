"""SDL's virtual joystick for the joystick tests (SDL >= 2.0.14); ``tests/conftest.py`` plugs one in."""

from __future__ import annotations

import ctypes
import os

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
STICK_NAME = b"pilsim test stick"


class VirtualStick:
    """A virtual SDL joystick the test moves by hand."""

    def __init__(self, sdl, axes: int = 4, buttons: int = 6) -> None:
        self.sdl = sdl
        self.desc = sdl.SDL_VirtualJoystickDesc()
        self.desc.version = sdl.SDL_VIRTUAL_JOYSTICK_DESC_VERSION
        self.desc.type = sdl.SDL_JOYSTICK_TYPE_FLIGHT_STICK
        self.desc.naxes, self.desc.nbuttons, self.desc.nhats = axes, buttons, 0
        self.desc.name = STICK_NAME
        self.handle = None
        self.attach()

    def attach(self) -> None:
        index = self.sdl.SDL_JoystickAttachVirtualEx(ctypes.byref(self.desc))
        if index < 0:
            pytest.skip(f"SDL cannot create a virtual joystick here: {self.sdl.SDL_GetError().decode()}")
        self.handle = self.sdl.SDL_JoystickOpen(index)
        self.instance = self.sdl.SDL_JoystickInstanceID(self.handle)

    def index(self) -> int:
        sdl = self.sdl
        return next(i for i in range(sdl.SDL_NumJoysticks()) if sdl.SDL_JoystickGetDeviceInstanceID(i) == self.instance)

    def axis(self, axis: int, value: int) -> None:
        assert self.sdl.SDL_JoystickSetVirtualAxis(self.handle, axis, value) == 0

    def button(self, button: int, down: bool) -> None:
        assert self.sdl.SDL_JoystickSetVirtualButton(self.handle, button, int(down)) == 0

    def detach(self) -> None:
        index = self.index()
        self.sdl.SDL_JoystickClose(self.handle)
        self.handle = None
        assert self.sdl.SDL_JoystickDetachVirtual(index) == 0
