//! A window drawn from a loop outside winit's (the Python package's `FollowEnv(render_mode=
//! "human")`): the caller keeps control, and each [`PumpedWindow::draw`] pumps winit's
//! events once (`EventLoopExtPumpEvents::pump_app_events`, which never blocks here) and then
//! draws a [`Frame`] with the renderer into the window's surface. No panels, no stepping: the
//! caller owns the simulation and says when to draw.
//!
//! winit allows one event loop per process, on the thread that made it, so the loop is made at
//! the first window and kept in a thread-local for every later one; windows of other threads
//! are refused with an error. A window the user closes stops drawing: `draw` returns `false`
//! from then on.

use crate::window::screenshot::read_back;
use crate::window::surface::WindowSurface;
use crate::{AppError, ScreenshotError, WindowError};
use proxemic_render::offscreen::{copy_to_readback, readback_buffer};
use proxemic_render::{Camera, Frame, Image, Renderer};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::marker::PhantomData;
use std::time::Duration;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::platform::pump_events::EventLoopExtPumpEvents;
use winit::window::WindowId;

/// Why a pumped window could not be opened or drawn.
#[derive(Debug, thiserror::Error)]
pub enum ShowError {
    /// No display server to open a window on (Linux and the BSDs: neither `DISPLAY` nor
    /// `WAYLAND_DISPLAY` is set).
    #[error("no display to open a window on: neither DISPLAY nor WAYLAND_DISPLAY is set")]
    NoDisplay,
    /// The event loop could not be made (once it failed, every later window fails the same
    /// way: winit makes one per process).
    #[error("the window's event loop could not start: {0}")]
    EventLoop(String),
    /// The event loop lives on another thread (the one that opened the first window).
    #[error(
        "windows can only be opened on the thread that opened the first one (winit's event \
         loop belongs to that thread)"
    )]
    OtherThread,
    /// The window, its surface or a screenshot failed.
    #[error(transparent)]
    App(#[from] AppError),
}

/// Whether a display server is there to open a window on; `Err` says why not.
pub fn display_available() -> Result<(), ShowError> {
    if cfg!(all(
        unix,
        not(any(
            target_os = "macos",
            target_os = "ios",
            target_os = "android"
        ))
    )) {
        let set = |name: &str| std::env::var_os(name).is_some_and(|v| !v.is_empty());
        if !(set("DISPLAY") || set("WAYLAND_DISPLAY") || set("WAYLAND_SOCKET")) {
            return Err(ShowError::NoDisplay);
        }
    }
    Ok(())
}

/// Where a window is in its life.
enum State {
    /// Asked for; made at the next pump.
    Opening,
    /// Shown, with its surface and renderer.
    Open(Box<Shown>),
    /// Closed by the user (or failed to open: the error, until it is reported).
    Closed(Option<AppError>),
}

/// A shown window's surface and the renderer drawing into it.
struct Shown {
    surface: WindowSurface,
    renderer: Renderer,
}

/// A window asked for by a [`PumpedWindow`].
struct Slot {
    size_px: [u32; 2],
    title: String,
    state: State,
}

/// Every pumped window of this thread: the application winit's events are handed to.
#[derive(Default)]
struct Windows {
    slots: BTreeMap<u64, Slot>,
    next_key: u64,
}

impl Windows {
    /// Makes the windows asked for since the last pump.
    fn open_pending(&mut self, event_loop: &ActiveEventLoop) {
        for slot in self.slots.values_mut() {
            if matches!(slot.state, State::Opening) {
                slot.state = match WindowSurface::open(event_loop, slot.size_px, &slot.title) {
                    Ok(surface) => {
                        let renderer = Renderer::new(&surface.gpu.device, surface.config.format);
                        State::Open(Box::new(Shown { surface, renderer }))
                    }
                    Err(e) => State::Closed(Some(e)),
                };
            }
        }
    }

    fn slot_of(&mut self, id: WindowId) -> Option<&mut Slot> {
        self.slots
            .values_mut()
            .find(|s| matches!(&s.state, State::Open(shown) if shown.surface.window.id() == id))
    }
}

impl ApplicationHandler for Windows {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        self.open_pending(event_loop);
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        // `resumed` comes once per event loop; later windows are made here.
        self.open_pending(event_loop);
    }

    fn window_event(&mut self, _: &ActiveEventLoop, id: WindowId, event: WindowEvent) {
        let Some(slot) = self.slot_of(id) else {
            return;
        };
        match event {
            // Dropping the surface and the window closes it.
            WindowEvent::CloseRequested => slot.state = State::Closed(None),
            WindowEvent::Resized(size) => {
                if let State::Open(shown) = &mut slot.state {
                    shown.surface.resize(size.width, size.height);
                }
            }
            _ => {}
        }
    }
}

/// The thread's event loop and its windows.
struct Pump {
    event_loop: EventLoop<()>,
    windows: Windows,
}

impl Pump {
    /// Hands winit's pending events to the windows, without waiting for more.
    fn pump(&mut self) {
        // `Exit` only follows `ActiveEventLoop::exit`, which nothing here calls.
        let _ = self
            .event_loop
            .pump_app_events(Some(Duration::ZERO), &mut self.windows);
    }
}

thread_local! {
    /// This thread's event loop: none yet, made, or why it could not be made.
    static PUMP: RefCell<Option<Result<Pump, String>>> = const { RefCell::new(None) };
}

/// Runs `f` on this thread's event loop, made at the first call.
fn with_pump<T>(f: impl FnOnce(&mut Pump) -> Result<T, ShowError>) -> Result<T, ShowError> {
    let run = |cell: &RefCell<Option<Result<Pump, String>>>| {
        let mut slot = cell.borrow_mut();
        if slot.is_none() {
            display_available()?;
            *slot = Some(make_event_loop());
        }
        match slot.as_mut().expect("made above") {
            Ok(pump) => f(pump),
            Err(e) if e.as_str() == RECREATION => Err(ShowError::OtherThread),
            Err(e) => Err(ShowError::EventLoop(e.clone())),
        }
    };
    // After the thread's locals are gone (a window dropped as the process ends) there is
    // nothing left to draw or close.
    PUMP.try_with(run)
        .unwrap_or_else(|_| Err(ShowError::EventLoop("the thread is ending".into())))
}

/// The text of winit's refusal to make a second event loop.
const RECREATION: &str = "recreation";

fn make_event_loop() -> Result<Pump, String> {
    let mut builder = EventLoop::builder();
    // The caller's thread need not be the process's main thread (a Python thread, say): the
    // windows stay on whichever thread made the loop.
    #[cfg(all(
        unix,
        not(any(target_os = "macos", target_os = "ios", target_os = "android"))
    ))]
    {
        use winit::platform::x11::EventLoopBuilderExtX11;
        builder.with_any_thread(true);
    }
    match builder.build() {
        Ok(event_loop) => Ok(Pump {
            event_loop,
            windows: Windows::default(),
        }),
        Err(winit::error::EventLoopError::RecreationAttempt) => Err(RECREATION.to_string()),
        Err(e) => Err(WindowError::from(e).to_string()),
    }
}

/// A window drawn on request (see the module docs). Not `Send`: it belongs to the thread
/// whose event loop made it.
pub struct PumpedWindow {
    key: u64,
    _thread_bound: PhantomData<*const ()>,
}

impl PumpedWindow {
    /// Opens a window of `size_px` titled `title`: the event loop is pumped until it is shown.
    pub fn open(size_px: [u32; 2], title: &str) -> Result<PumpedWindow, ShowError> {
        with_pump(|pump| {
            let key = pump.windows.next_key;
            pump.windows.next_key += 1;
            pump.windows.slots.insert(
                key,
                Slot {
                    size_px,
                    title: title.to_string(),
                    state: State::Opening,
                },
            );
            // The first pump makes it (in `resumed` or `about_to_wait`); a few more are allowed
            // for a platform that delivers those later.
            for _ in 0..10 {
                pump.pump();
                if !matches!(pump.windows.slots[&key].state, State::Opening) {
                    break;
                }
            }
            let slot = pump.windows.slots.get_mut(&key).expect("inserted above");
            match &mut slot.state {
                State::Open(_) => Ok(PumpedWindow {
                    key,
                    _thread_bound: PhantomData,
                }),
                State::Closed(error) => {
                    let e = error.take();
                    pump.windows.slots.remove(&key);
                    Err(match e {
                        Some(e) => ShowError::App(e),
                        None => ShowError::EventLoop("the window closed at once".into()),
                    })
                }
                State::Opening => {
                    pump.windows.slots.remove(&key);
                    Err(ShowError::EventLoop(
                        "the event loop did not make the window".into(),
                    ))
                }
            }
        })
    }

    /// Pumps the events, then draws `frame` through `camera` into the window and presents it.
    /// `false` (drawing nothing) once the user has closed the window.
    pub fn draw(&mut self, frame: &Frame, camera: &Camera) -> Result<bool, ShowError> {
        self.present(frame, camera, false)
            .map(|shown| shown.is_some())
    }

    /// [`PumpedWindow::draw`], also reading the drawn surface back: the image the window
    /// shows, or `None` once it is closed (or when the surface had no texture to draw into).
    pub fn draw_and_read_back(
        &mut self,
        frame: &Frame,
        camera: &Camera,
    ) -> Result<Option<Image>, ShowError> {
        self.present(frame, camera, true)
            .map(|shown| shown.and_then(|image| image))
    }

    /// Whether the window is still shown (the user has not closed it); pumps the events first.
    pub fn is_open(&self) -> bool {
        with_pump(|pump| {
            pump.pump();
            Ok(matches!(
                pump.windows.slots.get(&self.key).map(|s| &s.state),
                Some(State::Open(_))
            ))
        })
        .unwrap_or(false)
    }

    /// The window's drawable size now, pixels (`None` once closed).
    pub fn size_px(&self) -> Option<[u32; 2]> {
        with_pump(|pump| {
            Ok(match pump.windows.slots.get(&self.key).map(|s| &s.state) {
                Some(State::Open(shown)) => {
                    Some([shown.surface.config.width, shown.surface.config.height])
                }
                _ => None,
            })
        })
        .unwrap_or(None)
    }

    /// `None` once closed, else `Some` of the read-back image when `read` asked for it.
    fn present(
        &mut self,
        frame: &Frame,
        camera: &Camera,
        read: bool,
    ) -> Result<Option<Option<Image>>, ShowError> {
        with_pump(|pump| {
            pump.pump();
            let Some(slot) = pump.windows.slots.get_mut(&self.key) else {
                return Ok(None);
            };
            let shown = match &mut slot.state {
                State::Open(shown) => shown,
                State::Closed(error) => {
                    return match error.take() {
                        Some(e) => Err(e.into()),
                        None => Ok(None),
                    };
                }
                State::Opening => return Ok(None),
            };
            Ok(Some(shown.draw(frame, camera, read)?))
        })
    }
}

impl Shown {
    /// Draws `frame` into the surface texture (read back when `read`) and presents it.
    fn draw(
        &mut self,
        frame: &Frame,
        camera: &Camera,
        read: bool,
    ) -> Result<Option<Image>, AppError> {
        let s = &mut self.surface;
        // A resized or lost surface is configured again and asked once more.
        let mut texture = None;
        for _ in 0..2 {
            match s.surface.get_current_texture() {
                wgpu::CurrentSurfaceTexture::Success(t)
                | wgpu::CurrentSurfaceTexture::Suboptimal(t) => {
                    texture = Some(t);
                    break;
                }
                wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                    s.surface.configure(&s.gpu.device, &s.config);
                }
                // Timeout or occluded: nothing to draw into this time.
                _ => break,
            }
        }
        let Some(texture) = texture else {
            return Ok(None);
        };
        let size_px = [s.config.width, s.config.height];
        let view = texture
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = s
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("pumped window"),
            });
        self.renderer.encode(
            &s.gpu.device,
            &s.gpu.queue,
            &mut encoder,
            &view,
            size_px,
            frame,
            camera,
        );
        let can_read = s.config.usage.contains(wgpu::TextureUsages::COPY_SRC);
        if read && !can_read {
            return Err(crate::GpuError::NoCopySource.into());
        }
        let readback = read.then(|| {
            let buffer = readback_buffer(&s.gpu.device, "pumped window", size_px);
            copy_to_readback(&mut encoder, &texture.texture, &buffer, size_px);
            buffer
        });
        s.gpu.queue.submit(std::iter::once(encoder.finish()));
        let image = match readback {
            Some(buffer) => Some(
                read_back(&s.gpu.device, &buffer, size_px, s.config.format)
                    .map_err(ScreenshotError::from)?,
            ),
            None => None,
        };
        s.window.pre_present_notify();
        s.gpu.queue.present(texture);
        Ok(image)
    }
}

impl Drop for PumpedWindow {
    fn drop(&mut self) {
        // The window goes with its slot; a pump lets the display server see it closed.
        let _ = with_pump(|pump| {
            pump.windows.slots.remove(&self.key);
            pump.pump();
            Ok(())
        });
    }
}
