# The fleet's one memory: PostgreSQL as a StatefulSet of one replica with its data on a
# PersistentVolumeClaim, and a Service every robot's orchestrator reaches it by
# (LOSAE_STORE=postgresql://losae@losae-postgres:5432/losae). With a managed database instead (a
# cloud provider's PostgreSQL 12 or newer), leave this file out of kustomization.yaml and point
# LOSAE_STORE at it; the orchestrators migrate the schema themselves on start.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: losae-postgres
  labels: {app.kubernetes.io/name: losae-postgres, app.kubernetes.io/part-of: losae}
spec:
  serviceName: losae-postgres
  replicas: 1
  selector:
    matchLabels: {app.kubernetes.io/name: losae-postgres}
  template:
    metadata:
      labels: {app.kubernetes.io/name: losae-postgres, app.kubernetes.io/part-of: losae}
    spec:
      securityContext: {runAsNonRoot: true, runAsUser: 999, fsGroup: 999}
      containers:
        - name: postgres
          image: postgres
          ports:
            - {name: postgres, containerPort: 5432}
          env:
            - {name: POSTGRES_USER, value: losae}
            - {name: POSTGRES_DB, value: losae}
            - {name: POSTGRES_PASSWORD_FILE, value: /etc/losae/postgres/password}
            - {name: PGDATA, value: /var/lib/postgresql/data/pgdata}
          resources:
            requests: {cpu: "250m", memory: 256Mi}
            limits: {memory: 1Gi}
          readinessProbe:
            exec: {command: ["pg_isready", "-U", "losae", "-d", "losae"]}
            periodSeconds: 10
          livenessProbe:
            exec: {command: ["pg_isready", "-U", "losae", "-d", "losae"]}
            initialDelaySeconds: 30
            periodSeconds: 20
          securityContext: {allowPrivilegeEscalation: false}
          volumeMounts:
            - {name: data, mountPath: /var/lib/postgresql/data}
            - {name: password, mountPath: /etc/losae/postgres, readOnly: true}
      volumes:
        - name: password
          secret: {secretName: losae-postgres}
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests: {storage: 10Gi}
---
apiVersion: v1
kind: Service
metadata:
  name: losae-postgres
  labels: {app.kubernetes.io/name: losae-postgres, app.kubernetes.io/part-of: losae}
spec:
  selector: {app.kubernetes.io/name: losae-postgres}
  ports:
    - {name: postgres, port: 5432, targetPort: postgres}
