// RixInterfaces.h: renderer services reachable from a plugin's context.
//
// A plugin asks its context for an interface by id; the renderer returns an
// object implementing it, or NULL when it does not offer that service.
// shadeops/host implements k_RixMessages (messages go to the renderer's error
// handler with the calling shader's position) and k_RixStorage (a locked,
// name-keyed store shared by every plugin of one renderer instance).
#ifndef SHL_RIXINTERFACES_H
#define SHL_RIXINTERFACES_H

enum RixInterfaceId {
  k_RixThreadUtils = 0,
  k_RixMessages = 1,
  k_RixStorage = 2,
  k_RixInterfaceCount
};

class RixContext;
typedef void (*RixCleanupFunc)(RixContext* context, void* data);

class RixInterface {
 public:
  virtual int GetVersion() const { return m_version; }

 protected:
  explicit RixInterface(int version) : m_version(version) {}
  virtual ~RixInterface() {}
  int m_version;
};

// printf-style messages. Error does not stop the render: the plugin still
// returns a status code from its entry function.
class RixMessages : public RixInterface {
 public:
  virtual void Error(const char* format, ...) = 0;
  virtual void Warning(const char* format, ...) = 0;
  virtual void Info(const char* format, ...) = 0;
  virtual void InfoAlways(const char* format, ...) = 0;

 protected:
  RixMessages() : RixInterface(1) {}
};

// Name-keyed storage. Get/Set/Clear are individually thread safe; Lock and
// Unlock bracket a read-modify-write sequence.
class RixStorage : public RixInterface {
 public:
  virtual void* Get(const char* key) = 0;
  virtual void Set(const char* key, void* data, RixCleanupFunc cleanup = 0) = 0;
  virtual void Clear(const char* key) = 0;
  virtual void Lock() = 0;
  virtual void Unlock() = 0;

 protected:
  RixStorage() : RixInterface(1) {}
};

class RixContext {
 public:
  virtual RixInterface* GetRixInterface(RixInterfaceId id) const = 0;

 protected:
  virtual ~RixContext() {}
};

#endif  // SHL_RIXINTERFACES_H
